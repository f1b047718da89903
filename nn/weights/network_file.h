// The DOA network in a .doaw file: tensor names "<layer>.weight" [outputs, inputs] and
// "<layer>.bias" [outputs] for every layer of kLayers (critic included), f32 or f16, plus the
// header's architecture id, normalisation and fixed-point activation scales.
#pragma once

#include <memory>
#include <string>

#include "common/result.h"
#include "nn/engine/network_weights.h"
#include "nn/weights/doaw.h"

namespace doa::nn {

// float_dtype: kF32 (exact) or kF16 (rounded to nearest even: half the size).
DoawFile NetworkToDoaw(const NetworkWeights& weights, DType float_dtype = DType::kF32);

// Rejects another architecture or normalisation, a bad input scale, missing, unknown,
// mis-shaped or non-finite tensors, naming the field.
Result<std::unique_ptr<NetworkWeights>> NetworkFromDoaw(const DoawFile& file);

Result<std::unique_ptr<NetworkWeights>> ReadNetworkFile(const std::string& path);
Status WriteNetworkFile(const std::string& path, const NetworkWeights& weights,
                        DType float_dtype = DType::kF32);

}  // namespace doa::nn
