// The directional fusion (slam/fusion.h, FusionMode::kDegenerateDirection): the weight along the
// weak axis and the fused pose of one particle.
#include "slam/fusion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace doa::slam {
namespace {

TEST(WeakAxisWeight, IsZeroAtZeroOneAtOneAndThePapersPullWithoutAWeakAxis) {
  for (const double r : {0.0, 0.01, 0.5, 1.0}) {
    EXPECT_EQ(WeakAxisWeight(0.0, r), 0.0);
    EXPECT_EQ(WeakAxisWeight(1.0, r), 1.0);
  }
  for (const double a : {0.1, 0.5, 0.9}) EXPECT_NEAR(WeakAxisWeight(a, 1.0), a, 1e-15);
  // A scan that says nothing along its weak axis (r → 0) leaves it to the odometry at any a > 0;
  // the weaker the axis, the more of it goes to the odometry.
  EXPECT_NEAR(WeakAxisWeight(0.5, 0.005), 0.5 / (0.5 + 0.5 * 0.005), 1e-15);
  EXPECT_GT(WeakAxisWeight(0.9, 0.005), 0.999);
  EXPECT_LT(WeakAxisWeight(0.9, 0.5), WeakAxisWeight(0.9, 0.05));
  EXPECT_EQ(WeakAxisWeight(std::nan(""), 0.1), 0.0);
}

ParticleRecord Particle(const Pose2D& motion, const Pose2D& matched) {
  ParticleRecord r;
  r.motion_pose = motion;
  r.matched_pose = matched;
  return r;
}

// A corridor along the world's x axis seen by a laser turned by 0.2 rad: the weak axis is the
// laser's −0.2 rad direction. a = 1 takes x from p_u and keeps p_z's y and heading.
TEST(DirectionalFusedPose, TakesOnlyTheWeakAxisFromTheMotionModel) {
  ScanInformation info;
  info.weak_axis_laser = {std::cos(-0.2), std::sin(-0.2)};
  info.weak_ratio = 0.0;
  const ParticleRecord p = Particle({10.30, 0.40, 0.25}, {10.10, 0.02, 0.2});
  const Pose2D full = DirectionalFusedPose(1.0, p, info, 0.0);
  EXPECT_NEAR(full.x_m, 10.30, 1e-12);
  EXPECT_NEAR(full.y_m, 0.02, 1e-12);
  EXPECT_EQ(full.yaw_rad, 0.2);
  const Pose2D none = DirectionalFusedPose(0.0, p, info, 0.0);
  EXPECT_EQ(none, p.matched_pose);
  // Half-way with r = 1 (no weak axis): half of the along-axis difference.
  info.weak_ratio = 1.0;
  const Pose2D half = DirectionalFusedPose(0.5, p, info, 0.0);
  EXPECT_NEAR(half.x_m, 10.20, 1e-12);
  EXPECT_NEAR(half.y_m, 0.02, 1e-12);
  // A lidar mounted turned by 90° sees the same corridor's weak axis as its own y axis.
  info.weak_axis_laser = {std::cos(-0.2 - std::numbers::pi / 2),
                          std::sin(-0.2 - std::numbers::pi / 2)};
  const Pose2D mounted = DirectionalFusedPose(1.0, p, info, std::numbers::pi / 2);
  EXPECT_NEAR(mounted.x_m, 10.30, 1e-12);
  EXPECT_NEAR(mounted.y_m, 0.02, 1e-12);
}

TEST(FusionModeName, RoundTrips) {
  for (FusionMode m : {FusionMode::kCentroidShift, FusionMode::kCovarianceWeighted,
                       FusionMode::kDegenerateDirection}) {
    EXPECT_EQ(ParseFusionMode(FusionModeName(m)), m);
  }
  EXPECT_FALSE(ParseFusionMode("magic").has_value());
}

}  // namespace
}  // namespace doa::slam
