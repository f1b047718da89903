// The DOA network (paper Section V-A, design "The DOA network"): its fixed dimensions, the tensor
// names of the weights file and the per-token input. Everything in nn/ is sized from here.
//
// Per token (one filter update):  120 inputs = 60 points (x, y)
//   pair     60 × [(x, y) -> 1]  own 2 weights + bias per point (the paper's 120×60 matrix M), ReLU
//   fc1      60 -> 128 ReLU        fc2   128 -> 256 ReLU            (backbone)
//   neck1   256 -> 128 ReLU        neck2 128 -> 128 ReLU            (neck)
//   q, k, v 128 -> 192 (3 heads × 64), attention over the 2 tokens, out 192 -> 64
//   pol1     64 -> 32 ReLU         pol2   32 -> 1, sigmoid = a       (policy, current token)
//   critic  256 -> 128 -> 64 -> 32 (ReLU) -> 1 on the current token's backbone (training only)
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace doa::nn {

// The architecture id stored in .doaw files; bump it when any dimension or layer changes.
inline constexpr std::uint32_t kArchitectureId = 1;

inline constexpr int kParticles = 30;  // fixed by the architecture (paper: "we set ... to 30")
inline constexpr int kPoints = 2 * kParticles;    // p_z and p_u of every particle
inline constexpr int kTokenInputs = 2 * kPoints;  // (x, y) per point
inline constexpr int kTokens = 2;                 // previous and current update
inline constexpr int kFc1 = 128;
inline constexpr int kFc2 = 256;  // backbone output, also the critic's input
inline constexpr int kNeck1 = 128;
inline constexpr int kNeck2 = 128;
inline constexpr int kHeads = 3;
inline constexpr int kHeadDim = 64;
inline constexpr int kAttention = kHeads * kHeadDim;  // 192
inline constexpr int kAttentionOut = 64;
inline constexpr int kPolicyHidden = 32;
inline constexpr int kCritic1 = 128;
inline constexpr int kCritic2 = 64;
inline constexpr int kCritic3 = 32;

// One token: point 2i is p_z of particle i, point 2i+1 its p_u (the paper's order
// X = [x_z, y_z, x_u, y_u]_i), each already normalised by BuildToken (nn/engine/normalize.h).
struct TokenInput {
  alignas(64) std::array<float, kTokenInputs> values{};
};

// Linear layers in file order: name, inputs, outputs. Weights are [outputs][inputs] row-major
// (torch's nn.Linear layout), biases [outputs]. The pair layer is "pair" with weight [60][2].
struct LayerSpec {
  std::string_view name;
  int inputs;
  int outputs;
};
inline constexpr std::array<LayerSpec, 15> kLayers = {{
    {"pair", 2, kPoints},
    {"fc1", kPoints, kFc1},
    {"fc2", kFc1, kFc2},
    {"neck1", kFc2, kNeck1},
    {"neck2", kNeck1, kNeck2},
    {"attn.q", kNeck2, kAttention},
    {"attn.k", kNeck2, kAttention},
    {"attn.v", kNeck2, kAttention},
    {"attn.out", kAttention, kAttentionOut},
    {"pol1", kAttentionOut, kPolicyHidden},
    {"pol2", kPolicyHidden, 1},
    {"critic1", kFc2, kCritic1},
    {"critic2", kCritic1, kCritic2},
    {"critic3", kCritic2, kCritic3},
    {"critic4", kCritic3, 1},
}};

// Activations whose int16 scales the fixed-point engine needs, in the order of the weights
// file's header (DoawHeader::activation_scales).
enum class Activation : int {
  kInputs = 0,
  kPairOut,
  kFc1Out,
  kFc2Out,
  kNeck1Out,
  kNeck2Out,
  kQueryOut,
  kKeyOut,
  kValueOut,
  kAttentionOutput,
  kPolicyHiddenOut,
  kCount
};
inline constexpr int kActivationCount = static_cast<int>(Activation::kCount);

}  // namespace doa::nn
