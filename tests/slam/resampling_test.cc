#include "slam/resampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace doa::slam {
namespace {

TEST(Resampling, NeffOfUniformAndDegenerateWeights) {
  std::vector<double> log_w(30, -5.0);
  std::vector<double> w(30);
  EXPECT_NEAR(NormaliseLogWeights(log_w, 3.0, w), 30.0, 1e-9);
  log_w[7] = 1e6;  // one particle dominates completely
  EXPECT_NEAR(NormaliseLogWeights(log_w, 3.0, w), 1.0, 1e-9);
  EXPECT_NEAR(w[7], 1.0, 1e-12);
}

TEST(Resampling, GainFlattensLikeGmapping) {
  // w ∝ exp((l − lmax) / (ogain · N)): two particles 60 apart in log likelihood with N = 2 and
  // ogain 3 differ by exp(−10).
  std::vector<double> log_w = {0.0, -60.0};
  std::vector<double> w(2);
  NormaliseLogWeights(log_w, 3.0, w);
  EXPECT_NEAR(w[1] / w[0], std::exp(-10.0), 1e-12);
}

TEST(Resampling, SystematicCountsAreFloorOrCeilOfExpected) {
  std::mt19937 prng(42);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> w(30);
    double sum = 0.0;
    for (double& v : w) sum += (v = std::pow(uniform(prng), 3.0));
    for (double& v : w) v /= sum;
    std::vector<std::uint32_t> idx(30);
    LowVarianceResample(w, uniform(prng), idx);
    std::vector<int> counts(30, 0);
    for (std::size_t m = 0; m < idx.size(); ++m) {
      ++counts[idx[m]];
      if (m > 0) {
        EXPECT_LE(idx[m - 1], idx[m]);
      }
    }
    for (std::size_t i = 0; i < w.size(); ++i) {
      const double expected = 30.0 * w[i];
      EXPECT_GE(counts[i], std::floor(expected) - 1e-9) << "particle " << i;
      EXPECT_LE(counts[i], std::ceil(expected) + 1e-9) << "particle " << i;
    }
  }
}

TEST(Resampling, MeanCountsAreWeightProportional) {
  // Averaged over many offsets the counts converge to N·w (unbiased), tested statistically.
  const std::vector<double> w = {0.5, 0.25, 0.125, 0.0625, 0.0625};
  std::mt19937 prng(42);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> mean(w.size(), 0.0);
  constexpr int kTrials = 20000;
  std::vector<std::uint32_t> idx(7);
  for (int t = 0; t < kTrials; ++t) {
    LowVarianceResample(w, uniform(prng), idx);
    for (std::uint32_t i : idx) mean[i] += 1.0 / kTrials;
  }
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_NEAR(mean[i], 7.0 * w[i], 0.02) << i;
}

}  // namespace
}  // namespace doa::slam
