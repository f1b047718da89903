// slam/cloud_statistics.h on clouds whose size and shape are known by construction.
#include "slam/cloud_statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace doa::slam {
namespace {

UpdateRecord RecordOf(std::vector<ParticleRecord>& storage) {
  UpdateRecord update;
  update.particles = storage;
  return update;
}

TEST(CloudStatisticsTest, ALineCloudHasAxisRatioZeroAndItsRmsSpread) {
  // p_u on a line at 30° through (4, -2), offsets ±0.1 and ±0.3 m: RMS sqrt((0.01 + 0.09) / 2).
  std::vector<ParticleRecord> particles(4);
  const double offsets[] = {-0.3, -0.1, 0.1, 0.3};
  for (std::size_t i = 0; i < 4; ++i) {
    const double d = offsets[i];
    particles[i].motion_pose = {4.0 + d * std::cos(0.5236), -2.0 + d * std::sin(0.5236), 0.5};
    particles[i].matched_pose = particles[i].motion_pose;
    particles[i].matched_pose.x_m += 0.02;  // every match 2 cm along x
  }
  const CloudStatistics s = ComputeCloudStatistics(RecordOf(particles));
  EXPECT_NEAR(s.motion_rms_spread_m, std::sqrt(0.05), 1e-9);
  EXPECT_NEAR(s.matched_rms_spread_m, std::sqrt(0.05), 1e-9);
  EXPECT_NEAR(s.motion_axis_ratio, 0.0, 1e-6);
  EXPECT_NEAR(s.mean_correction_m, 0.02, 1e-9);
  EXPECT_EQ(s.correction_axis_ratio, 0.0);  // identical corrections: no spread at all
}

TEST(CloudStatisticsTest, ARoundCloudHasAxisRatioOne) {
  std::vector<ParticleRecord> particles(8);
  for (std::size_t i = 0; i < 8; ++i) {
    const double angle = std::numbers::pi / 4.0 * static_cast<double>(i);  // on a 5 cm circle
    particles[i].motion_pose = {0.05 * std::cos(angle), 0.05 * std::sin(angle), 0.0};
    particles[i].matched_pose = {0.0, 0.0, 0.0};  // the matcher pulls every particle to centre
  }
  const CloudStatistics s = ComputeCloudStatistics(RecordOf(particles));
  EXPECT_NEAR(s.motion_rms_spread_m, 0.05, 1e-9);
  EXPECT_NEAR(s.motion_axis_ratio, 1.0, 1e-6);
  EXPECT_NEAR(s.matched_rms_spread_m, 0.0, 1e-12);
  EXPECT_NEAR(s.mean_correction_m, 0.05, 1e-9);
  EXPECT_NEAR(s.correction_axis_ratio, 1.0, 1e-6);
}

TEST(CloudStatisticsTest, AnEmptyRecordGivesZeros) {
  std::vector<ParticleRecord> none;
  const CloudStatistics s = ComputeCloudStatistics(RecordOf(none));
  EXPECT_EQ(s.motion_rms_spread_m, 0.0);
  EXPECT_EQ(s.motion_axis_ratio, 0.0);
}

}  // namespace
}  // namespace doa::slam
