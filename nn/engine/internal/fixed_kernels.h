// Integer linear-layer kernels: int16 weights × int16 activations, int32 accumulation (bounded
// per channel when quantising, nn/engine/quantize.h), one Requantize per output. Internal to
// nn/engine. Integer sums are exact and order-free, so the reference, blocked and NEON kernels
// return bit-identical outputs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "nn/engine/requantize.h"

#if defined(__ARM_NEON)
#include <arm_neon.h>
#endif

namespace doa::nn::internal {

inline constexpr int kIntOutputBlock = 16;

template <bool kRelu>
inline std::int16_t Finish(std::int32_t acc, QuantMultiplier m) noexcept {
  const std::int32_t v = Requantize(acc, m);
  return SaturateToInt16(kRelu && v < 0 ? 0 : v);
}

// weight [out][in].
template <int kIn, int kOut, bool kRelu>
inline void QLinearReference(const std::int16_t* weight, const std::int32_t* bias,
                             const QuantMultiplier* m, const std::int16_t* x,
                             std::int16_t* y) noexcept {
  for (int o = 0; o < kOut; ++o) {
    const std::int16_t* row = weight + static_cast<std::ptrdiff_t>(o) * kIn;
    std::int32_t acc = bias[o];
    for (int i = 0; i < kIn; ++i) acc += row[i] * x[i];
    y[o] = Finish<kRelu>(acc, m[o]);
  }
}

// packed [in][out]: 16 outputs per pass, vectorised by the compiler across outputs.
template <int kIn, int kOut, bool kRelu>
inline void QLinearBlocked(const std::int16_t* packed, const std::int32_t* bias,
                           const QuantMultiplier* m, const std::int16_t* x,
                           std::int16_t* y) noexcept {
  static_assert(kOut % kIntOutputBlock == 0, "outputs must be a multiple of the block");
  for (int ob = 0; ob < kOut; ob += kIntOutputBlock) {
    std::int32_t acc[kIntOutputBlock];
    for (int j = 0; j < kIntOutputBlock; ++j) acc[j] = bias[ob + j];
    const std::int16_t* column = packed + ob;
    for (int i = 0; i < kIn; ++i) {
      const std::int32_t xi = x[i];
      for (int j = 0; j < kIntOutputBlock; ++j) acc[j] += column[j] * xi;
      column += kOut;
    }
    for (int j = 0; j < kIntOutputBlock; ++j) y[ob + j] = Finish<kRelu>(acc[j], m[ob + j]);
  }
}

#if defined(__ARM_NEON)
// packed [in][out]; widening multiply-accumulate (smlal, smlal2) of 16 int16 weights by one
// int16 lane.
template <int kIn, int kOut, bool kRelu>
inline void QLinearNeon(const std::int16_t* packed, const std::int32_t* bias,
                        const QuantMultiplier* m, const std::int16_t* x, std::int16_t* y) noexcept {
  static_assert(kOut % kIntOutputBlock == 0, "outputs must be a multiple of the block");
  static_assert(kIn % 4 == 0, "inputs must be a multiple of 4");
  for (int ob = 0; ob < kOut; ob += kIntOutputBlock) {
    int32x4_t a0 = vld1q_s32(bias + ob);
    int32x4_t a1 = vld1q_s32(bias + ob + 4);
    int32x4_t a2 = vld1q_s32(bias + ob + 8);
    int32x4_t a3 = vld1q_s32(bias + ob + 12);
    const std::int16_t* column = packed + ob;
    auto step = [&](int16x4_t xv, auto lane) {
      const int16x8_t lo = vld1q_s16(column);
      const int16x8_t hi = vld1q_s16(column + 8);
      a0 = vmlal_lane_s16(a0, vget_low_s16(lo), xv, decltype(lane)::value);
      a1 = vmlal_high_lane_s16(a1, lo, xv, decltype(lane)::value);
      a2 = vmlal_lane_s16(a2, vget_low_s16(hi), xv, decltype(lane)::value);
      a3 = vmlal_high_lane_s16(a3, hi, xv, decltype(lane)::value);
      column += kOut;
    };
    for (int i = 0; i < kIn; i += 4) {
      const int16x4_t xv = vld1_s16(x + i);
      step(xv, std::integral_constant<int, 0>{});
      step(xv, std::integral_constant<int, 1>{});
      step(xv, std::integral_constant<int, 2>{});
      step(xv, std::integral_constant<int, 3>{});
    }
    alignas(16) std::int32_t acc[kIntOutputBlock];
    vst1q_s32(acc, a0);
    vst1q_s32(acc + 4, a1);
    vst1q_s32(acc + 8, a2);
    vst1q_s32(acc + 12, a3);
    for (int j = 0; j < kIntOutputBlock; ++j) y[ob + j] = Finish<kRelu>(acc[j], m[ob + j]);
  }
}
#endif

template <class T>
inline void PackTransposedInt(const T* weight, int inputs, int outputs, T* packed) noexcept {
  for (int o = 0; o < outputs; ++o) {
    for (int i = 0; i < inputs; ++i) {
      packed[static_cast<std::ptrdiff_t>(i) * outputs + o] =
          weight[static_cast<std::ptrdiff_t>(o) * inputs + i];
    }
  }
}

}  // namespace doa::nn::internal
