// IEEE 754 binary16 <-> binary32 by bit manipulation, so that a .doaw f16 tensor expands to the
// same floats on every platform (no dependence on the compiler's _Float16 support).
#pragma once

#include <bit>
#include <cstdint>

namespace doa::nn {

// Exact: every half is a float.
inline float HalfToFloat(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000U) << 16;
  std::uint32_t exponent = (h >> 10) & 0x1FU;
  std::uint32_t mantissa = h & 0x3FFU;
  if (exponent == 0x1FU) return std::bit_cast<float>(sign | 0x7F800000U | (mantissa << 13));
  if (exponent == 0) {
    if (mantissa == 0) return std::bit_cast<float>(sign);
    // Subnormal half: normalise into a float exponent.
    exponent = 127 - 15 + 1;
    while ((mantissa & 0x400U) == 0) {
      mantissa <<= 1;
      --exponent;
    }
    mantissa &= 0x3FFU;
    return std::bit_cast<float>(sign | (exponent << 23) | (mantissa << 13));
  }
  return std::bit_cast<float>(sign | ((exponent + 127 - 15) << 23) | (mantissa << 13));
}

// Round to nearest, ties to even; overflow gives ±inf, NaN stays NaN.
inline std::uint16_t FloatToHalf(float f) {
  const std::uint32_t x = std::bit_cast<std::uint32_t>(f);
  const auto sign = static_cast<std::uint16_t>((x >> 16) & 0x8000U);
  const std::uint32_t abs = x & 0x7FFFFFFFU;
  if (abs >= 0x7F800000U) {
    return static_cast<std::uint16_t>(sign | 0x7C00U | (abs > 0x7F800000U ? 0x200U : 0U));
  }
  if (abs >= 0x477FF000U) return static_cast<std::uint16_t>(sign | 0x7C00U);  // rounds past 65504
  if (abs < 0x38800000U) {
    // Result is subnormal (or zero): shift the full mantissa into place with RNE.
    if (abs < 0x33000000U) return sign;  // below half the smallest subnormal
    const std::uint32_t exponent = abs >> 23;
    const std::uint32_t mantissa = (abs & 0x7FFFFFU) | 0x800000U;
    const std::uint32_t shift = 126 - exponent;  // value = mantissa · 2^(exponent − 126) half ulps
    const std::uint32_t value = mantissa >> shift;
    const std::uint32_t remainder = mantissa & ((1U << shift) - 1U);
    const std::uint32_t halfway = 1U << (shift - 1);
    std::uint32_t rounded = value;
    if (remainder > halfway || (remainder == halfway && (value & 1U) != 0)) ++rounded;
    return static_cast<std::uint16_t>(sign | rounded);
  }
  // Normal: rebias the exponent, round the 13 dropped mantissa bits.
  std::uint32_t value = abs - ((127U - 15U) << 23);
  const std::uint32_t remainder = value & 0x1FFFU;
  value >>= 13;
  if (remainder > 0x1000U || (remainder == 0x1000U && (value & 1U) != 0)) ++value;
  return static_cast<std::uint16_t>(sign | value);
}

}  // namespace doa::nn
