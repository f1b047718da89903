// The network in fixed point: int16 weights with one scale per output channel, int32 biases,
// int16 activations with one scale per tensor (the weights file's activation scales), and the
// Q31 multipliers that rescale every accumulator (nn/engine/requantize.h).
//
// Per layer with n inputs, input scale s_in, output scale s_out and output channel o:
//   s_w[o] = max( max_i |w[o][i]| / 32767,                                       (int16 range)
//                 (|b[o]| / s_in + 32767 · Σ_i |w[o][i]|) / (2^31 − 1 − ½ − 32767 · n / 2) )
//   q_w    = round(w / s_w[o]) ∈ [-32767, 32767]
//   q_b[o] = round(b[o] / (s_in · s_w[o]))                     (the accumulator's scale)
//   m[o]   = s_in · s_w[o] / s_out                              (Requantize multiplier)
// The second term of s_w is the finest scale for which |q_b| + 32767 · Σ_i |q_w| ≤ 2^31 − 1
// (each rounding adds at most ½), so the int32 accumulation cannot overflow for any int16
// input; QuantizeNetwork checks that bound exactly in integers for every channel. A trained
// row's Σ|w| is a few tens of max|w|, so the weights keep 10–12 bits where per-channel int8
// kept 7: on the trained agent int8 was the dominant error (6.1e-3 on a, nn/README.md).
// Quantisation uses only IEEE-exact operations (sums, division, products, frexp, rounding;
// the build sets -ffp-contract=off), so the same file quantises to the same integers on every
// platform.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "common/result.h"
#include "nn/doa_network.h"
#include "nn/engine/network_weights.h"
#include "nn/engine/requantize.h"

namespace doa::nn {

template <int kIn, int kOut>
struct QuantLinear {
  static constexpr int kInputs = kIn;
  static constexpr int kOutputs = kOut;
  alignas(64) std::array<std::int16_t, static_cast<std::size_t>(kIn* kOut)> weight{};  // [out][in]
  alignas(64) std::array<std::int32_t, static_cast<std::size_t>(kOut)> bias{};
  std::array<QuantMultiplier, static_cast<std::size_t>(kOut)> multiplier{};
};

// The input is int32 at s_input · 2^-8, not int16 at s_input. On the retrained agent the int16
// input step (s_input = 7.2e-4 scaled, 7e-5 m) alone moved a by 2.9e-3 (budget 2e-3), 2.5e-3 of
// it from the widest feature, p_z x (range 11.8; the narrow p_z y, range 1.4: 6.7e-4), so
// per-feature scales would not help; a finer step does (2^-8: 1.4e-5; doa-nn-parity-probe,
// nn/README.md). Only the pair layer sees the input, 2 products per output, so it sums in
// int64: |acc| ≤ 2 · 32767 · kInputMax + 2^31 · 2^8 < 2^41, no bound to check; +1.6 %
// instructions per inference. The saturation range stays ±32767 · s_input (headroom 2).
inline constexpr int kInputFractionBits = 8;
inline constexpr std::int32_t kInputMax = 32767 << kInputFractionBits;

struct QuantNetwork {
  // 2^kInputFractionBits / s_input: q_input = round(x · this), an int32 at s_input · 2^-8.
  float input_inverse_scale = 0.0F;
  // Its bias is at s_input · s_w (as every layer's), its multiplier at s_input · 2^-8 · s_w.
  QuantLinear<2, kPoints> pair;
  QuantLinear<kPoints, kFc1> fc1;
  QuantLinear<kFc1, kFc2> fc2;
  QuantLinear<kFc2, kNeck1> neck1;
  QuantLinear<kNeck1, kNeck2> neck2;
  QuantLinear<kNeck2, kAttention> query;
  QuantLinear<kNeck2, kAttention> key;
  QuantLinear<kNeck2, kAttention> value;
  QuantLinear<kAttention, kAttentionOut> attention_out;  // input: the context, at the value scale
  QuantLinear<kAttentionOut, kPolicyHidden> pol1;
  QuantLinear<kPolicyHidden, 1> pol2;  // output: the logit in Q12 for SigmoidQ15
  // Head score difference q·(k_cur − k_prev) (int64, scale s_q·s_k) → Q12: s_q·s_k/√64 · 4096.
  QuantMultiplier score;
  // Context Σ p·v with p in Q15 → the value scale: 2^-15.
  QuantMultiplier context;
};

// Needs calibrated activation scales in weights.metadata (nn/engine/calibrate.h); an error names
// the layer and channel whose accumulator bound or multiplier does not fit.
Result<std::unique_ptr<QuantNetwork>> QuantizeNetwork(const NetworkWeights& weights);

}  // namespace doa::nn
