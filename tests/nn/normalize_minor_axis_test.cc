// Normalisation 3 (minor-axis scale, nn/engine/normalize.h): the token's size says how elongated
// the p_u cloud is, whatever its absolute size.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "nn/engine/normalize.h"

namespace doa::nn {
namespace {

constexpr InputNormalization kMinorAxis{kMinorAxisScaleNormalization, kDefaultCloudScaleMaxPerM};

// p_u spread by along_m along the direction yaw_rad (the particles' heading) and by across_m
// across it, around (3, −1); p_z = p_u (the size of the p_u points is what is tested).
std::array<Pose2D, kParticles> MakeCloud(std::mt19937& prng, double along_m, double across_m,
                                         double yaw_rad) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::array<Pose2D, kParticles> cloud;
  for (Pose2D& p : cloud) {
    const double u = along_m * unit(prng);
    const double v = across_m * unit(prng);
    p = {3.0 + u * std::cos(yaw_rad) - v * std::sin(yaw_rad),
         -1.0 + u * std::sin(yaw_rad) + v * std::cos(yaw_rad), yaw_rad};
  }
  return cloud;
}

// RMS of the p_u points of a token (values 2, 3 of every particle's four).
double MotionRms(const TokenInput& t) {
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < kParticles; ++i) {
    sum_sq += static_cast<double>(t.values[4 * i + 2] * t.values[4 * i + 2] +
                                  t.values[4 * i + 3] * t.values[4 * i + 3]);
  }
  return std::sqrt(sum_sq / kParticles);
}

TEST(MinorAxisNormalizeTest, ARoundCloudSpansAFewUnitsAtAnySize) {
  for (double size_m : {0.005, 0.05, 1.0}) {  // the simulator's office … Intel's widest clouds
    std::mt19937 prng(5);
    const auto cloud = MakeCloud(prng, size_m, size_m, 0.3);
    const double rms = MotionRms(BuildToken(cloud, cloud, kMinorAxis));
    EXPECT_GT(rms, 1.2) << size_m;  // √2 for an exactly round cloud, the sample is not exact
    EXPECT_LT(rms, 3.0) << size_m;
  }
}

TEST(MinorAxisNormalizeTest, ACloudOnALineSpansTheClampAlongItsAxis) {
  std::mt19937 prng(9);
  // The featureless corridor: 0.97 m along the heading, axis ratio 0.005.
  const auto line = MakeCloud(prng, 0.97, 0.005 * 0.97, -1.1);
  const TokenInput t = BuildToken(line, line, kMinorAxis);
  float largest_along = 0.0F;
  double across_sq = 0.0;
  for (std::size_t i = 0; i < kParticles; ++i) {
    largest_along = std::max(largest_along, std::fabs(t.values[4 * i + 2]));
    across_sq += static_cast<double>(t.values[4 * i + 3] * t.values[4 * i + 3]);
  }
  EXPECT_EQ(largest_along, kMaxCloudScaledValue);
  EXPECT_NEAR(std::sqrt(across_sq / kParticles), 1.0, 0.25);  // across: the unit by construction
  // The cloud-scale normalisation makes the same line about as large as a round cloud.
  EXPECT_LT(MotionRms(BuildToken(line, line, {kCloudScaleNormalization, 1000.0F})), 1.01);
}

TEST(MinorAxisNormalizeTest, CoincidentParticlesUseTheLargestScaleAndStayFinite) {
  std::array<Pose2D, kParticles> motion;
  motion.fill({2.0, 1.0, 0.0});
  std::array<Pose2D, kParticles> matched = motion;
  matched[0].x_m += 0.002;  // 2 mm at 1000/m: 2.0
  const TokenInput t = BuildToken(motion, matched, kMinorAxis);
  for (float v : t.values) EXPECT_TRUE(std::isfinite(v));
  EXPECT_NEAR(t.values[0], 2.0F, 1e-3F);
  // Particles on an exact line: zero minor spread, largest scale, every value within the clamp.
  std::array<Pose2D, kParticles> line;
  for (std::size_t i = 0; i < kParticles; ++i) line[i] = {0.01 * static_cast<double>(i), 0.0, 0.0};
  for (float v : BuildToken(line, line, kMinorAxis).values) {
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_LE(std::fabs(v), kMaxCloudScaledValue);
  }
}

TEST(MinorAxisNormalizeTest, Names) {
  EXPECT_EQ(*ParseNormalizationName("minor-axis-scale"), kMinorAxisScaleNormalization);
  EXPECT_EQ(NormalizationName(kMinorAxisScaleNormalization), "minor-axis-scale");
  EXPECT_TRUE(ValidateNormalization(kMinorAxis).ok());
  EXPECT_FALSE(ValidateNormalization({kMinorAxisScaleNormalization, -1.0F}).ok());
}

}  // namespace
}  // namespace doa::nn
