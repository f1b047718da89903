// Float linear-layer kernels over fixed-size arrays. Internal to nn/engine.
//
// Reference: weights [out][in], one dot product per output (what torch's nn.Linear computes).
// Blocked:   weights packed [in][out]; 16 outputs per pass accumulate x[i]·column, so there is no
//            float reduction and the compiler vectorises across outputs (SSE2 / NEON) without
//            -ffast-math. Each output sums in the same order as the reference.
// Neon:      the blocked layout with explicit NEON FMAs, 4 inputs per step (vfmaq_laneq_f32).
#pragma once

#include <algorithm>
#include <cstddef>

#if defined(__ARM_NEON)
#include <arm_neon.h>
#endif

namespace doa::nn::internal {

inline constexpr int kOutputBlock = 16;

template <int kIn, int kOut, bool kRelu>
inline void LinearReference(const float* weight, const float* bias, const float* x,
                            float* y) noexcept {
  for (int o = 0; o < kOut; ++o) {
    const float* row = weight + static_cast<std::ptrdiff_t>(o) * kIn;
    float acc = bias[o];
    for (int i = 0; i < kIn; ++i) acc += row[i] * x[i];
    y[o] = kRelu ? std::max(acc, 0.0F) : acc;
  }
}

template <int kIn, int kOut, bool kRelu>
inline void LinearBlocked(const float* packed, const float* bias, const float* x,
                          float* y) noexcept {
  static_assert(kOut % kOutputBlock == 0, "outputs must be a multiple of the block");
  for (int ob = 0; ob < kOut; ob += kOutputBlock) {
    float acc[kOutputBlock];
    for (int j = 0; j < kOutputBlock; ++j) acc[j] = bias[ob + j];
    const float* column = packed + ob;
    for (int i = 0; i < kIn; ++i) {
      const float xi = x[i];
      for (int j = 0; j < kOutputBlock; ++j) acc[j] += column[j] * xi;
      column += kOut;
    }
    for (int j = 0; j < kOutputBlock; ++j) y[ob + j] = kRelu ? std::max(acc[j], 0.0F) : acc[j];
  }
}

#if defined(__ARM_NEON)
template <int kIn, int kOut, bool kRelu>
inline void LinearNeon(const float* packed, const float* bias, const float* x, float* y) noexcept {
  static_assert(kOut % kOutputBlock == 0, "outputs must be a multiple of the block");
  static_assert(kIn % 4 == 0, "inputs must be a multiple of 4");
  for (int ob = 0; ob < kOut; ob += kOutputBlock) {
    float32x4_t a0 = vld1q_f32(bias + ob);
    float32x4_t a1 = vld1q_f32(bias + ob + 4);
    float32x4_t a2 = vld1q_f32(bias + ob + 8);
    float32x4_t a3 = vld1q_f32(bias + ob + 12);
    const float* column = packed + ob;
    for (int i = 0; i < kIn; i += 4) {
      const float32x4_t xv = vld1q_f32(x + i);
      float32x4x4_t w = vld1q_f32_x4(column);
      a0 = vfmaq_laneq_f32(a0, w.val[0], xv, 0);
      a1 = vfmaq_laneq_f32(a1, w.val[1], xv, 0);
      a2 = vfmaq_laneq_f32(a2, w.val[2], xv, 0);
      a3 = vfmaq_laneq_f32(a3, w.val[3], xv, 0);
      w = vld1q_f32_x4(column + kOut);
      a0 = vfmaq_laneq_f32(a0, w.val[0], xv, 1);
      a1 = vfmaq_laneq_f32(a1, w.val[1], xv, 1);
      a2 = vfmaq_laneq_f32(a2, w.val[2], xv, 1);
      a3 = vfmaq_laneq_f32(a3, w.val[3], xv, 1);
      w = vld1q_f32_x4(column + 2 * kOut);
      a0 = vfmaq_laneq_f32(a0, w.val[0], xv, 2);
      a1 = vfmaq_laneq_f32(a1, w.val[1], xv, 2);
      a2 = vfmaq_laneq_f32(a2, w.val[2], xv, 2);
      a3 = vfmaq_laneq_f32(a3, w.val[3], xv, 2);
      w = vld1q_f32_x4(column + 3 * kOut);
      a0 = vfmaq_laneq_f32(a0, w.val[0], xv, 3);
      a1 = vfmaq_laneq_f32(a1, w.val[1], xv, 3);
      a2 = vfmaq_laneq_f32(a2, w.val[2], xv, 3);
      a3 = vfmaq_laneq_f32(a3, w.val[3], xv, 3);
      column += 4 * kOut;
    }
    if constexpr (kRelu) {
      const float32x4_t zero = vdupq_n_f32(0.0F);
      a0 = vmaxq_f32(a0, zero);
      a1 = vmaxq_f32(a1, zero);
      a2 = vmaxq_f32(a2, zero);
      a3 = vmaxq_f32(a3, zero);
    }
    vst1q_f32(y + ob, a0);
    vst1q_f32(y + ob + 4, a1);
    vst1q_f32(y + ob + 8, a2);
    vst1q_f32(y + ob + 12, a3);
  }
}
#endif

// Packs a [out][in] weight matrix into the [in][out] layout of LinearBlocked / LinearNeon.
inline void PackTransposed(const float* weight, int inputs, int outputs, float* packed) noexcept {
  for (int o = 0; o < outputs; ++o) {
    for (int i = 0; i < inputs; ++i) {
      packed[static_cast<std::ptrdiff_t>(i) * outputs + o] =
          weight[static_cast<std::ptrdiff_t>(o) * inputs + i];
    }
  }
}

}  // namespace doa::nn::internal
