// Fixed-point arithmetic of the int engine, TFLite-Micro style: real = scale · q (symmetric, zero
// point 0), every rescale is one Q31 multiplier and a binary shift computed when the network is
// quantised, and the only non-linearity besides ReLU is a sigmoid lookup table. All of it is
// integer arithmetic, so the results are bit-identical on x86-64 and aarch64.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace doa::nn {

// A positive real multiplier m = multiplier · 2^(shift − 31), multiplier in [2^30, 2^31).
struct QuantMultiplier {
  std::int32_t multiplier = 0;
  std::int32_t shift = 0;
};

// Decomposes m (frexp) into a Q31 mantissa and exponent; false if m is not positive and finite or
// lies outside [2^-69, 2^30], where Requantize's shift would leave its range.
inline bool QuantizeMultiplier(double m, QuantMultiplier* out) {
  if (!std::isfinite(m) || !(m > 0.0)) return false;
  int exponent = 0;
  const double fraction = std::frexp(m, &exponent);  // m = fraction · 2^exponent, fraction ∈ [½, 1)
  auto mantissa = static_cast<std::int64_t>(std::llround(std::ldexp(fraction, 31)));
  if (mantissa == (std::int64_t{1} << 31)) {
    mantissa /= 2;
    ++exponent;
  }
  if (exponent > 30 || exponent < -69) return false;
  out->multiplier = static_cast<std::int32_t>(mantissa);
  out->shift = exponent;
  return true;
}

__extension__ typedef __int128 Int128;

// THE requantise function: round(acc · m) to the nearest integer, ties away from zero, saturated
// to int32. The 128-bit product is exact for any int64 accumulator, so no overflow case exists;
// callers clamp further to int16 where the next layer needs it.
inline std::int32_t Requantize(std::int64_t acc, QuantMultiplier m) noexcept {
  const int total_shift = 31 - m.shift;  // in [1, 100] by QuantizeMultiplier
  // Fast path with the same result: a layer's int32 accumulator times M < 2^31 fits in 62 bits,
  // and magnitude + half stays below 2^63.
  if (acc >= std::numeric_limits<std::int32_t>::min() &&
      acc <= std::numeric_limits<std::int32_t>::max() && total_shift <= 62) {
    const std::int64_t p = acc * m.multiplier;
    const std::int64_t half = std::int64_t{1} << (total_shift - 1);
    const std::int64_t magnitude = ((p < 0 ? -p : p) + half) >> total_shift;
    const std::int64_t rounded = p < 0 ? -magnitude : magnitude;
    if (rounded > std::numeric_limits<std::int32_t>::max()) {
      return std::numeric_limits<std::int32_t>::max();
    }
    if (rounded < std::numeric_limits<std::int32_t>::min()) {
      return std::numeric_limits<std::int32_t>::min();
    }
    return static_cast<std::int32_t>(rounded);
  }
  const Int128 product = static_cast<Int128>(acc) * m.multiplier;
  const Int128 half = static_cast<Int128>(1) << (total_shift - 1);
  const Int128 magnitude = ((product < 0 ? -product : product) + half) >> total_shift;
  const Int128 rounded = product < 0 ? -magnitude : magnitude;
  if (rounded > std::numeric_limits<std::int32_t>::max()) {
    return std::numeric_limits<std::int32_t>::max();
  }
  if (rounded < std::numeric_limits<std::int32_t>::min()) {
    return std::numeric_limits<std::int32_t>::min();
  }
  return static_cast<std::int32_t>(rounded);
}

inline std::int16_t SaturateToInt16(std::int32_t v) noexcept {
  if (v > 32767) return 32767;
  if (v < -32767) return -32767;  // symmetric range: -32768 is never produced
  return static_cast<std::int16_t>(v);
}

// Formats around the sigmoid: its input is Q12 (real = z / 4096), its output Q15 (a = q / 32768).
inline constexpr int kLogitFractionBits = 12;
inline constexpr std::int32_t kProbabilityOne = 1 << 15;

namespace internal {

// exp for the table, evaluated by the compiler (constexpr), so both targets get the same bits:
// exp(x) = (Taylor series of exp(x / 256))^256, accurate to ~1e-14 on [-8, 8].
constexpr double ConstexprExp(double x) {
  const double r = x / 256.0;
  double term = 1.0;
  double sum = 1.0;
  for (int k = 1; k < 16; ++k) {
    term *= r / k;
    sum += term;
  }
  for (int k = 0; k < 8; ++k) sum *= sum;
  return sum;
}

// Sigmoid at z = -8 + k/32, k = 0..512, in Q15 (rounded to nearest).
constexpr std::array<std::int32_t, 513> MakeSigmoidTable() {
  std::array<std::int32_t, 513> table{};
  for (int k = 0; k <= 512; ++k) {
    const double z = -8.0 + k / 32.0;
    const double s = 1.0 / (1.0 + ConstexprExp(-z));
    table[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(s * kProbabilityOne + 0.5);
  }
  return table;
}

}  // namespace internal

inline constexpr std::array<std::int32_t, 513> kSigmoidTableQ15 = internal::MakeSigmoidTable();

// sigmoid(z / 4096) · 32768 by the table and linear interpolation between its 1/32 steps
// (interpolation error ≤ h²/8 · max|σ''| ≈ 1.2e-5, under half an LSB); saturates outside ±8.
inline std::int32_t SigmoidQ15(std::int32_t z_q12) noexcept {
  constexpr std::int32_t kRange = 8 << kLogitFractionBits;  // ±8.0
  const std::int32_t z = z_q12 < -kRange ? -kRange : (z_q12 > kRange ? kRange : z_q12);
  const auto u = static_cast<std::uint32_t>(z + kRange);  // [0, 65536], 128 per table step
  const std::uint32_t index = u >> 7;
  if (index >= 512) return kSigmoidTableQ15[512];
  const std::int32_t low = kSigmoidTableQ15[index];
  const std::int32_t high = kSigmoidTableQ15[index + 1];
  const auto fraction = static_cast<std::int32_t>(u & 127U);
  return low + (((high - low) * fraction + 64) >> 7);
}

}  // namespace doa::nn
