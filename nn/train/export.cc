#include "nn/train/export.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <cmath>
#include <filesystem>

#include "common/atomic_file.h"
#include "nn/engine/calibrate.h"
#include "nn/engine/fixed_engine.h"
#include "nn/engine/float_engine.h"
#include "nn/engine/normalize.h"
#include "nn/engine/quantize.h"
#include "nn/weights/network_file.h"

namespace doa::train {

using nn::DoaNet;
namespace {

// a from torch in double precision for every state, with `weights` loaded into a fresh module.
std::vector<double> TorchActions(const nn::NetworkWeights& weights,
                                 const std::vector<RecordedState>& states) {
  torch::NoGradGuard no_grad;
  DoaNet net;
  nn::LoadNetworkWeights(weights, *net);
  net->to(torch::kDouble);
  const auto n = static_cast<std::int64_t>(states.size());
  torch::Tensor tokens = torch::empty({n, nn::kTokens, nn::kTokenInputs}, torch::kDouble);
  auto access = tokens.accessor<double, 3>();
  for (std::int64_t i = 0; i < n; ++i) {
    const nn::TokenPair& o = states[static_cast<std::size_t>(i)].observation;
    for (std::int64_t v = 0; v < nn::kTokenInputs; ++v) {
      access[i][0][v] = static_cast<double>(o.previous.values[static_cast<std::size_t>(v)]);
      access[i][1][v] = static_cast<double>(o.current.values[static_cast<std::size_t>(v)]);
    }
  }
  const torch::Tensor a = net->forward(tokens).a.contiguous();
  return std::vector<double>(a.data_ptr<double>(), a.data_ptr<double>() + n);
}

}  // namespace

Result<ParityResult> CheckParity(const std::string& path,
                                 const std::vector<RecordedState>& states) {
  if (states.empty()) return Error{path + ": parity check needs recorded states"};
  Result<std::unique_ptr<nn::NetworkWeights>> weights = nn::ReadNetworkFile(path);
  if (!weights) return weights.error();
  Result<std::unique_ptr<nn::QuantNetwork>> quant = nn::QuantizeNetwork(**weights);
  if (!quant) return Error{path + ": " + quant.error().message};
  const std::vector<double> reference = TorchActions(**weights, states);
  const nn::FloatEngine float_reference(**weights, nn::KernelKind::kReference);
  const nn::FloatEngine float_optimized(**weights, nn::KernelKind::kOptimized);
  const nn::FixedEngine fixed(**quant, nn::KernelKind::kOptimized);
  ParityResult r;
  r.file = path;
  r.states = states.size();
  for (std::size_t i = 0; i < states.size(); ++i) {
    const nn::TokenPair& o = states[i].observation;
    const double a_ref = static_cast<double>(float_reference.Infer(o.current, o.previous));
    const double a_opt = static_cast<double>(float_optimized.Infer(o.current, o.previous));
    const double a_fix = static_cast<double>(fixed.InferQ15(o.current, o.previous)) / 32768.0;
    r.max_float_reference = std::max(r.max_float_reference, std::abs(a_ref - reference[i]));
    r.max_float_optimized = std::max(r.max_float_optimized, std::abs(a_opt - reference[i]));
    const double d_fix = std::abs(a_fix - reference[i]);
    if (d_fix > r.max_fixed) {
      r.max_fixed = d_fix;
      r.worst_fixed_state = i;
    }
  }
  r.ok = r.max_float_reference <= kFloatParityBudget &&
         r.max_float_optimized <= kFloatParityBudget && r.max_fixed <= kFixedParityBudget;
  return r;
}

std::string FormatParity(const ParityResult& p) {
  return fmt::format(
      "{}: {} states  float reference max|Δa| {:.3g}  float optimised {:.3g} (budget {:.0e})  "
      "fixed {:.3g} (budget {:.0e}, worst state {})  {}",
      p.file, p.states, p.max_float_reference, p.max_float_optimized, kFloatParityBudget,
      p.max_fixed, kFixedParityBudget, p.worst_fixed_state, p.ok ? "OK" : "FAILED");
}

Result<ExportResult> ExportPolicy(nn::DoaNetImpl& net, const std::vector<RecordedState>& states,
                                  const nn::InputNormalization& normalization,
                                  const std::string& out_dir, const std::string& name) {
  if (states.size() < 2) return Error{"export needs at least two recorded states"};
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return Error{fmt::format("{}: cannot create: {}", out_dir, ec.message())};
  // Calibrate on every other state; the parity check then also covers states it never saw.
  std::vector<nn::TokenPair> calibration;
  for (std::size_t i = 0; i < states.size(); i += 2) calibration.push_back(states[i].observation);

  nn::NetworkWeights weights = nn::ToNetworkWeights(net);
  if (Status s = nn::ValidateNormalization(normalization); !s.ok()) return s.error();
  weights.metadata.normalization_id = normalization.id;
  weights.metadata.input_scale_per_m = normalization.scale_per_m;
  nn::CalibrateActivationScales(calibration, &weights);

  // The f16 file: round the weights first so that its calibration sees what the engines load.
  nn::NetworkWeights half = weights;
  {
    torch::NoGradGuard no_grad;
    DoaNet rounded;
    nn::LoadNetworkWeights(weights, *rounded);
    for (torch::Tensor& p : rounded->parameters()) p.copy_(p.to(torch::kHalf).to(torch::kFloat));
    half = nn::ToNetworkWeights(*rounded);
    half.metadata = weights.metadata;
    nn::CalibrateActivationScales(calibration, &half);
  }

  ExportResult result;
  result.float_path = out_dir + "/" + name + ".doaw";
  result.f16_path = out_dir + "/" + name + "-f16.doaw";
  if (Status s = nn::WriteNetworkFile(result.float_path, weights, nn::DType::kF32); !s.ok()) {
    return s.error();
  }
  if (Status s = nn::WriteNetworkFile(result.f16_path, half, nn::DType::kF16); !s.ok()) {
    return s.error();
  }
  Result<ParityResult> p32 = CheckParity(result.float_path, states);
  if (!p32) return p32.error();
  Result<ParityResult> p16 = CheckParity(result.f16_path, states);
  if (!p16) return p16.error();
  result.float_parity = *p32;
  result.f16_parity = *p16;
  const std::string report = FormatParity(*p32) + "\n" + FormatParity(*p16) + "\n";
  if (Status s = WriteFileAtomically(out_dir + "/parity.txt", report); !s.ok()) return s.error();
  if (!p32->ok || !p16->ok) return Error{"engine parity check failed:\n" + report};
  return result;
}

}  // namespace doa::train
