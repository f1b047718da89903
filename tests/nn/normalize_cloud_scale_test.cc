// Normalisation 2 (cloud scale, nn/engine/normalize.h): the token keeps the clouds' shape and
// drops their size, is bounded, and the names and checks that go with it.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "nn/engine/normalize.h"

namespace doa::nn {
namespace {

struct Clouds {
  std::array<Pose2D, kParticles> motion;   // p_u
  std::array<Pose2D, kParticles> matched;  // p_z
};

// p_u spread by sigma_m around (x, y), p_z shifted by shift_m along x plus 20 % of sigma_m noise.
Clouds MakeClouds(std::mt19937& prng, double x_m, double y_m, double sigma_m, double shift_m) {
  std::normal_distribution<double> unit(0.0, 1.0);
  Clouds c;
  for (std::size_t i = 0; i < kParticles; ++i) {
    c.motion[i] = {x_m + sigma_m * unit(prng), y_m + sigma_m * unit(prng), 0.4 + 0.02 * unit(prng)};
    c.matched[i] = {c.motion[i].x_m + shift_m + 0.2 * sigma_m * unit(prng),
                    c.motion[i].y_m + 0.2 * sigma_m * unit(prng), c.motion[i].yaw_rad};
  }
  return c;
}

// The same clouds k times larger about the motion centroid (yaws unchanged).
Clouds Scaled(const Clouds& c, double k) {
  double gx = 0.0;
  double gy = 0.0;
  for (const Pose2D& p : c.motion) {
    gx += p.x_m / kParticles;
    gy += p.y_m / kParticles;
  }
  Clouds out = c;
  for (std::size_t i = 0; i < kParticles; ++i) {
    out.motion[i].x_m = gx + k * (c.motion[i].x_m - gx);
    out.motion[i].y_m = gy + k * (c.motion[i].y_m - gy);
    out.matched[i].x_m = gx + k * (c.matched[i].x_m - gx);
    out.matched[i].y_m = gy + k * (c.matched[i].y_m - gy);
  }
  return out;
}

constexpr InputNormalization kCloudScale{kCloudScaleNormalization, kDefaultCloudScaleMaxPerM};

TEST(CloudScaleNormalizeTest, AWiderCloudOfTheSameShapeGivesTheSameToken) {
  std::mt19937 prng(7);
  const Clouds narrow = MakeClouds(prng, 3.0, -1.0, 0.01, 0.004);  // the simulator's 1 cm
  for (double k : {4.0, 20.0, 150.0}) {                            // up to Intel's 1.5 m
    const Clouds wide = Scaled(narrow, k);
    const TokenInput a = BuildToken(narrow.motion, narrow.matched, kCloudScale);
    const TokenInput b = BuildToken(wide.motion, wide.matched, kCloudScale);
    for (std::size_t v = 0; v < kTokenInputs; ++v) {
      EXPECT_NEAR(b.values[v], a.values[v], 1e-4F) << "value " << v << " at " << k << "x";
    }
    // With a fixed scale the same two clouds differ k-fold: what this normalisation removes.
    const TokenInput fixed_a = BuildToken(narrow.motion, narrow.matched, kDefaultInputScalePerM);
    const TokenInput fixed_b = BuildToken(wide.motion, wide.matched, kDefaultInputScalePerM);
    EXPECT_NEAR(fixed_b.values[2], static_cast<float>(k) * fixed_a.values[2],
                1e-3F * static_cast<float>(k));
  }
}

TEST(CloudScaleNormalizeTest, MotionPointsHaveUnitRmsAndShapeSurvives) {
  std::mt19937 prng(11);
  Clouds line = MakeClouds(prng, 0.0, 0.0, 0.3, 0.05);
  // A corridor-like cloud: spread only along the heading (yaw 0.4), none across it.
  for (std::size_t i = 0; i < kParticles; ++i) {
    const double along = line.motion[i].x_m;
    line.motion[i].x_m = along * std::cos(0.4);
    line.motion[i].y_m = along * std::sin(0.4);
    line.matched[i] = line.motion[i];
  }
  const TokenInput t = BuildToken(line.motion, line.matched, kCloudScale);
  double sum_sq = 0.0;
  double across_sq = 0.0;
  for (std::size_t i = 0; i < kParticles; ++i) {
    const float ux = t.values[4 * i + 2];
    const float uy = t.values[4 * i + 3];
    sum_sq += static_cast<double>(ux * ux + uy * uy);
    across_sq += static_cast<double>(uy * uy);
  }
  EXPECT_NEAR(std::sqrt(sum_sq / kParticles), 1.0, 1e-4);
  EXPECT_LT(std::sqrt(across_sq / kParticles), 0.05);  // the heading frame keeps it a line
}

TEST(CloudScaleNormalizeTest, CoincidentParticlesUseTheLargestScale) {
  std::array<Pose2D, kParticles> motion;
  motion.fill({2.0, 1.0, 0.0});
  std::array<Pose2D, kParticles> matched = motion;
  matched[0].x_m += 0.002;  // 2 mm ahead at the largest scale (1000/m): 2.0
  const TokenInput t = BuildToken(motion, matched, kCloudScale);
  for (float v : t.values) EXPECT_TRUE(std::isfinite(v));
  EXPECT_NEAR(t.values[0], 2.0F, 1e-3F);
  EXPECT_EQ(t.values[2], 0.0F);
}

TEST(CloudScaleNormalizeTest, AMatchFarOutsideTheCloudIsClamped) {
  std::mt19937 prng(3);
  Clouds c = MakeClouds(prng, 0.0, 0.0, 0.01, 0.0);
  c.matched[5].x_m += 5.0;  // 500 RMS spreads away
  c.matched[6].y_m -= 5.0;
  const TokenInput t = BuildToken(c.motion, c.matched, kCloudScale);
  float largest = 0.0F;
  for (float v : t.values) largest = std::max(largest, std::fabs(v));
  EXPECT_EQ(largest, kMaxCloudScaledValue);
  // The fixed-scale normalisation is not clamped (unchanged for the weights trained with it).
  const TokenInput fixed = BuildToken(c.motion, c.matched, kDefaultInputScalePerM);
  float fixed_largest = 0.0F;
  for (float v : fixed.values) fixed_largest = std::max(fixed_largest, std::fabs(v));
  EXPECT_GT(fixed_largest, 40.0F);
}

TEST(CloudScaleNormalizeTest, NamesAndValidation) {
  EXPECT_EQ(*ParseNormalizationName("cloud-scale"), kCloudScaleNormalization);
  EXPECT_EQ(*ParseNormalizationName("fixed-scale"), kFixedScaleNormalization);
  EXPECT_EQ(NormalizationName(kCloudScaleNormalization), "cloud-scale");
  const Result<std::uint32_t> bad = ParseNormalizationName("unit");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("'unit'"), std::string::npos);
  EXPECT_TRUE(ValidateNormalization(kCloudScale).ok());
  const Status unknown = ValidateNormalization({4, 10.0F});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("normalization_id 4"), std::string::npos);
  EXPECT_FALSE(ValidateNormalization({kCloudScaleNormalization, 0.0F}).ok());
  EXPECT_FALSE(ValidateNormalization({kFixedScaleNormalization, NAN}).ok());
}

}  // namespace
}  // namespace doa::nn
