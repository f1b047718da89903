// The network's parameters in float, as torch holds them: one struct of fixed-size arrays per
// layer (weights [outputs][inputs] row-major, biases [outputs]) plus the metadata of the weights
// file that the engines need (input scale, fixed-point activation scales).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "nn/doa_network.h"

namespace doa::nn {

template <int kIn, int kOut>
struct LinearWeights {
  static constexpr int kInputs = kIn;
  static constexpr int kOutputs = kOut;
  alignas(64) std::array<float, static_cast<std::size_t>(kIn* kOut)> weight{};
  alignas(64) std::array<float, static_cast<std::size_t>(kOut)> bias{};
};

// A mutable view of one layer, so file I/O and the torch bridge can walk kLayers generically.
struct LayerView {
  std::span<float> weight;
  std::span<float> bias;
};

struct NetworkMetadata {
  // How BuildToken normalised the inputs (nn/engine/normalize.h); checked on load.
  std::uint32_t normalization_id = 0;
  // Input = metres relative to g_u in the heading frame × input_scale_per_m (normalisation 1),
  // or × min(input_scale_per_m, 1/cloud RMS spread) (normalisation 2).
  float input_scale_per_m = 0.0F;
  // Real value per int16 step of each Activation (fixed-point engine); all zero = not calibrated.
  std::array<float, kActivationCount> activation_scales{};
};

struct NetworkWeights {
  NetworkMetadata metadata;
  LinearWeights<2, kPoints> pair;  // point j: (x, y) -> 1 with its own weight[j][0..1], bias[j]
  LinearWeights<kPoints, kFc1> fc1;
  LinearWeights<kFc1, kFc2> fc2;
  LinearWeights<kFc2, kNeck1> neck1;
  LinearWeights<kNeck1, kNeck2> neck2;
  LinearWeights<kNeck2, kAttention> query;
  LinearWeights<kNeck2, kAttention> key;
  LinearWeights<kNeck2, kAttention> value;
  LinearWeights<kAttention, kAttentionOut> attention_out;
  LinearWeights<kAttentionOut, kPolicyHidden> pol1;
  LinearWeights<kPolicyHidden, 1> pol2;
  LinearWeights<kFc2, kCritic1> critic1;
  LinearWeights<kCritic1, kCritic2> critic2;
  LinearWeights<kCritic2, kCritic3> critic3;
  LinearWeights<kCritic3, 1> critic4;
};

struct ConstLayerView {
  std::span<const float> weight;
  std::span<const float> bias;
};

// The layer with index `layer` of kLayers (same order as the fields above); empty if out of range.
LayerView Layer(NetworkWeights& weights, std::size_t layer);
ConstLayerView Layer(const NetworkWeights& weights, std::size_t layer);

inline bool IsCalibrated(const NetworkMetadata& metadata) {
  for (const float scale : metadata.activation_scales) {
    if (!(scale > 0.0F)) return false;
  }
  return true;
}

}  // namespace doa::nn
