#include "nn/weights/network_file.h"

#include <bit>
#include <cmath>
#include <cstring>

#include "nn/engine/normalize.h"
#include "nn/weights/half.h"

namespace doa::nn {
namespace {

Error Fail(const std::string& message) { return Error{"doaw: " + message}; }

DoawTensor Encode(const std::string& name, std::span<const float> values,
                  std::vector<std::uint32_t> shape, DType dtype) {
  DoawTensor t{name, dtype, std::move(shape), {}};
  t.data.resize(values.size() * DTypeBytes(dtype));
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (dtype == DType::kF16) {
      const std::uint16_t h = FloatToHalf(values[i]);
      t.data[2 * i] = static_cast<std::uint8_t>(h);
      t.data[2 * i + 1] = static_cast<std::uint8_t>(h >> 8);
    } else {
      const auto bits = std::bit_cast<std::uint32_t>(values[i]);
      for (std::size_t k = 0; k < 4; ++k)
        t.data[4 * i + k] = static_cast<std::uint8_t>(bits >> (8 * k));
    }
  }
  return t;
}

Status Decode(const DoawFile& file, const std::string& name, std::vector<std::uint32_t> shape,
              std::span<float> out) {
  const DoawTensor* t = file.Find(name);
  if (t == nullptr) return Fail("tensor '" + name + "' is missing");
  if (t->dtype != DType::kF32 && t->dtype != DType::kF16) {
    return Fail("tensor '" + name + "'.dtype " + DTypeName(t->dtype) + " is not f32 or f16");
  }
  if (t->shape != shape) {
    std::string got;
    std::string want;
    for (const auto d : t->shape) got += (got.empty() ? "" : ",") + std::to_string(d);
    for (const auto d : shape) want += (want.empty() ? "" : ",") + std::to_string(d);
    return Fail("tensor '" + name + "'.shape [" + got + "] does not match the network's [" + want +
                "]");
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    float v = 0.0F;
    if (t->dtype == DType::kF16) {
      v = HalfToFloat(static_cast<std::uint16_t>(t->data[2 * i] | (t->data[2 * i + 1] << 8)));
    } else {
      std::uint32_t bits = 0;
      for (std::size_t k = 0; k < 4; ++k) bits |= std::uint32_t{t->data[4 * i + k]} << (8 * k);
      v = std::bit_cast<float>(bits);
    }
    if (!std::isfinite(v)) {
      return Fail("tensor '" + name + "' element " + std::to_string(i) + " is not finite");
    }
    out[i] = v;
  }
  return Status::Ok();
}

std::uint32_t Dim(int v) { return static_cast<std::uint32_t>(v); }

}  // namespace

DoawFile NetworkToDoaw(const NetworkWeights& weights, DType float_dtype) {
  DoawFile file;
  file.header.architecture_id = kArchitectureId;
  file.header.normalization_id = weights.metadata.normalization_id;
  file.header.input_scale_per_m = weights.metadata.input_scale_per_m;
  if (IsCalibrated(weights.metadata)) {
    file.header.activation_scales.assign(weights.metadata.activation_scales.begin(),
                                         weights.metadata.activation_scales.end());
  }
  for (std::size_t l = 0; l < kLayers.size(); ++l) {
    const LayerSpec& spec = kLayers[l];
    const ConstLayerView view = Layer(weights, l);
    const std::string name(spec.name);
    file.tensors.push_back(
        Encode(name + ".weight", view.weight, {Dim(spec.outputs), Dim(spec.inputs)}, float_dtype));
    file.tensors.push_back(Encode(name + ".bias", view.bias, {Dim(spec.outputs)}, float_dtype));
  }
  return file;
}

Result<std::unique_ptr<NetworkWeights>> NetworkFromDoaw(const DoawFile& file) {
  const DoawHeader& h = file.header;
  if (h.architecture_id != kArchitectureId) {
    return Fail("header.architecture_id " + std::to_string(h.architecture_id) +
                " is not the DOA network this engine runs (" + std::to_string(kArchitectureId) +
                ")");
  }
  if (Status s = ValidateNormalization({h.normalization_id, h.input_scale_per_m}); !s.ok()) {
    return Fail("header." + s.error().message);
  }
  auto weights = std::make_unique<NetworkWeights>();
  weights->metadata.normalization_id = h.normalization_id;
  weights->metadata.input_scale_per_m = h.input_scale_per_m;
  if (!h.activation_scales.empty()) {
    if (h.activation_scales.size() != kActivationCount) {
      return Fail("header.activation_scale_count " + std::to_string(h.activation_scales.size()) +
                  " is neither 0 (uncalibrated) nor " + std::to_string(kActivationCount));
    }
    for (std::size_t i = 0; i < h.activation_scales.size(); ++i) {
      const float s = h.activation_scales[i];
      if (!std::isfinite(s) || !(s > 0.0F)) {
        return Fail("header.activation_scales[" + std::to_string(i) + "] " + std::to_string(s) +
                    " is not a positive number");
      }
      weights->metadata.activation_scales[i] = s;
    }
  }
  for (std::size_t l = 0; l < kLayers.size(); ++l) {
    const LayerSpec& spec = kLayers[l];
    const LayerView view = Layer(*weights, l);
    const std::string name(spec.name);
    if (Status s =
            Decode(file, name + ".weight", {Dim(spec.outputs), Dim(spec.inputs)}, view.weight);
        !s) {
      return s.error();
    }
    if (Status s = Decode(file, name + ".bias", {Dim(spec.outputs)}, view.bias); !s)
      return s.error();
  }
  if (file.tensors.size() != 2 * kLayers.size()) {
    for (const DoawTensor& t : file.tensors) {
      bool known = false;
      for (const LayerSpec& spec : kLayers) {
        const std::string name(spec.name);
        known = known || t.name == name + ".weight" || t.name == name + ".bias";
      }
      if (!known) return Fail("tensor '" + t.name + "' is not part of the DOA network");
    }
  }
  return weights;
}

Result<std::unique_ptr<NetworkWeights>> ReadNetworkFile(const std::string& path) {
  Result<DoawFile> file = ReadDoawFile(path);
  if (!file) return file.error();
  Result<std::unique_ptr<NetworkWeights>> weights = NetworkFromDoaw(*file);
  if (!weights) return Error{weights.error().message + " (in " + path + ")"};
  return weights;
}

Status WriteNetworkFile(const std::string& path, const NetworkWeights& weights, DType float_dtype) {
  return WriteDoawFile(path, NetworkToDoaw(weights, float_dtype));
}

}  // namespace doa::nn
