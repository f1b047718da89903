// The plain float forward pass, layer by layer, keeping every activation: the reference that
// the optimised kernels and the fixed-point engine are checked against, and the source of the
// activation ranges for quantisation (nn/engine/calibrate.h).
#pragma once

#include <array>
#include <cmath>

#include "nn/doa_network.h"
#include "nn/engine/network_weights.h"

namespace doa::nn {

struct TokenTrace {
  std::array<float, kPoints> pair{};
  std::array<float, kFc1> fc1{};
  std::array<float, kFc2> fc2{};  // backbone output, the critic's input
  std::array<float, kNeck1> neck1{};
  std::array<float, kNeck2> neck2{};
  std::array<float, kAttention> query{};
  std::array<float, kAttention> key{};
  std::array<float, kAttention> value{};
};

struct DecisionTrace {
  std::array<float, kHeads> attention_current{};  // softmax weight of the current token, per head
  std::array<float, kAttention> context{};
  std::array<float, kAttentionOut> attention_out{};
  std::array<float, kPolicyHidden> pol1{};
  float logit = 0.0F;
  float a = 0.0F;  // the degeneracy factor, sigmoid(logit)
};

void ReferenceEncode(const NetworkWeights& weights, const TokenInput& token, TokenTrace* trace);

// Attention of the current token's query over the keys of (previous, current), then the policy
// head. Only the current token's output is needed for a, so the previous token's query is not.
void ReferenceDecide(const NetworkWeights& weights, const TokenTrace& current,
                     const TokenTrace& previous, DecisionTrace* trace);

// The critic's value of the current token (training only; here for checks against torch).
float ReferenceCritic(const NetworkWeights& weights, const TokenTrace& current);

// Scaled dot-product attention of one query over the two tokens, for all heads: writes the
// context (192) and the current token's softmax weight per head. Shared by the float kernels.
void AttendOverTwoTokens(const float* query, const float* key_current, const float* value_current,
                         const float* key_previous, const float* value_previous, float* context,
                         float* weight_current) noexcept;

inline float Sigmoid(float x) noexcept { return 1.0F / (1.0F + std::exp(-x)); }

}  // namespace doa::nn
