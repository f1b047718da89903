// The fixed-point inference engine: int16 weights, int16 activations, int32 accumulation (the
// input is int32 at a 2^8 finer step and the pair layer sums in int64, quantize.h), a sigmoid
// table for the 2-token softmax and the output (nn/engine/requantize.h). Integer only
// after the input quantisation, so a is bit-identical on x86-64 and aarch64. No allocation, no
// exceptions after construction.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "nn/doa_network.h"
#include "nn/engine/float_engine.h"
#include "nn/engine/quantize.h"

namespace doa::nn {

struct FixedTokenFeatures {
  alignas(64) std::array<std::int16_t, kAttention> query{};
  alignas(64) std::array<std::int16_t, kAttention> key{};
  alignas(64) std::array<std::int16_t, kAttention> value{};
};

class FixedEngine {
 public:
  FixedEngine(const QuantNetwork& network, KernelKind kernel);
  ~FixedEngine();
  FixedEngine(const FixedEngine&) = delete;
  FixedEngine& operator=(const FixedEngine&) = delete;

  void Encode(const TokenInput& token, FixedTokenFeatures* features) const noexcept;
  // a in Q15: a = DecideQ15 / 32768, in [0, 32768].
  std::int32_t DecideQ15(const FixedTokenFeatures& current,
                         const FixedTokenFeatures& previous) const noexcept;
  float Decide(const FixedTokenFeatures& current,
               const FixedTokenFeatures& previous) const noexcept;
  std::int32_t InferQ15(const TokenInput& current, const TokenInput& previous) const noexcept;

  KernelKind kernel() const { return kernel_; }

 private:
  KernelKind kernel_;
  std::unique_ptr<QuantNetwork> network_;  // layers repacked [in][out] for kOptimized
};

// The input quantisation of the fixed engine: round(x · inverse_scale) with inverse_scale =
// 2^kInputFractionBits / s_input, saturated to ±kInputMax (the int16 range of s_input); NaN
// becomes 0.
std::int32_t QuantizeInput(float x, float inverse_scale) noexcept;

}  // namespace doa::nn
