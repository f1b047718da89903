// A small, fast, portable random stream per particle (xoshiro256++, Blackman & Vigna 2019) and a
// Gaussian from it (Marsaglia's polar method). Same bits on every platform for a given seed, and
// each particle slot owns one stream, so results do not depend on which thread ran what.
#pragma once

#include <cmath>
#include <cstdint>

namespace doa::slam {

class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed = 0) { Seed(seed); }

  // SplitMix64 expands the seed into the 256-bit state (the generator's authors' advice).
  void Seed(std::uint64_t seed) {
    for (auto& word : state_) {
      seed += 0x9E3779B97F4A7C15ULL;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      word = z ^ (z >> 31);
    }
    has_spare_ = false;
  }

  std::uint64_t Next() {
    const std::uint64_t result = Rotl(state_[0] + state_[3], 23) + state_[0];
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = Rotl(state_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

  // N(0, sigma²); sigma ≤ 0 gives 0 without consuming randomness (GMapping's sampleGaussian).
  double Gaussian(double sigma) {
    if (!(sigma > 0.0)) return 0.0;
    if (has_spare_) {
      has_spare_ = false;
      return sigma * spare_;
    }
    double u = 0.0;
    double v = 0.0;
    double q = 0.0;
    do {
      u = 2.0 * Uniform() - 1.0;
      v = 2.0 * Uniform() - 1.0;
      q = u * u + v * v;
    } while (q >= 1.0 || q == 0.0);
    const double f = std::sqrt(-2.0 * std::log(q) / q);
    spare_ = v * f;
    has_spare_ = true;
    return sigma * u * f;
  }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t state_[4] = {};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace doa::slam
