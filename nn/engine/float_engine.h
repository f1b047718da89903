// The float inference engine: packed weights in fixed-size arrays, no allocation, no exceptions
// and no logging after construction. Encode() runs one token up to its attention projections;
// Decide() runs the attention over (previous, current) and the policy head to a ∈ (0, 1).
#pragma once

#include <array>
#include <memory>
#include <string_view>

#include "nn/doa_network.h"
#include "nn/engine/network_weights.h"

namespace doa::nn {

enum class KernelKind {
  kReference,  // plain dot products over torch's layout (nn/engine/float_reference.h)
  kOptimized,  // NEON intrinsics on aarch64, the compiler-vectorised blocked layout elsewhere
};

std::string_view KernelName(KernelKind kind);

// What the engine keeps of one token for the attention: its query, key and value.
struct FloatTokenFeatures {
  alignas(64) std::array<float, kAttention> query{};
  alignas(64) std::array<float, kAttention> key{};
  alignas(64) std::array<float, kAttention> value{};
};

class FloatEngine {
 public:
  // Copies (and for kOptimized repacks) the inference layers; the critic is not kept.
  FloatEngine(const NetworkWeights& weights, KernelKind kernel);
  ~FloatEngine();
  FloatEngine(const FloatEngine&) = delete;
  FloatEngine& operator=(const FloatEngine&) = delete;

  void Encode(const TokenInput& token, FloatTokenFeatures* features) const noexcept;
  float Decide(const FloatTokenFeatures& current,
               const FloatTokenFeatures& previous) const noexcept;
  // Both tokens from scratch: Encode(previous), Encode(current), Decide.
  float Infer(const TokenInput& current, const TokenInput& previous) const noexcept;

  KernelKind kernel() const { return kernel_; }
  const NetworkMetadata& metadata() const { return metadata_; }

 private:
  struct Packed;
  KernelKind kernel_;
  NetworkMetadata metadata_;
  std::unique_ptr<Packed> packed_;
};

}  // namespace doa::nn
