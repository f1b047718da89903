#include "daemon/odometry_ring.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "common/monotonic_clock.h"

namespace doa::daemon {
namespace {

OdometrySample Sample(std::int64_t stamp_ns, double x_m, double yaw_rad = 0.0) {
  OdometrySample sample;
  sample.stamp_ns = stamp_ns;
  sample.pose = {x_m, 0.0, yaw_rad};
  return sample;
}

TEST(OdometryRing, EmptyRing) {
  OdometryRing ring(8);
  EXPECT_EQ(ring.At(0).lookup, OdometryLookup::kEmpty);
  EXPECT_EQ(ring.Extrapolate(0).lookup, OdometryLookup::kEmpty);
}

TEST(OdometryRing, InterpolatesBetweenNeighbours) {
  OdometryRing ring(8);
  ASSERT_TRUE(ring.Push(Sample(1000, 0.0)));
  ASSERT_TRUE(ring.Push(Sample(2000, 1.0, 0.2)));
  ASSERT_TRUE(ring.Push(Sample(3000, 3.0, 0.4)));
  const OdometryAt mid = ring.At(2500);
  ASSERT_EQ(mid.lookup, OdometryLookup::kInterpolated);
  EXPECT_DOUBLE_EQ(mid.pose.x_m, 2.0);
  EXPECT_NEAR(mid.pose.yaw_rad, 0.3, 1e-12);
  const OdometryAt exact = ring.At(2000);
  ASSERT_EQ(exact.lookup, OdometryLookup::kExact);
  EXPECT_DOUBLE_EQ(exact.pose.x_m, 1.0);
  EXPECT_EQ(ring.At(3001).lookup, OdometryLookup::kNotYet);
  EXPECT_EQ(ring.At(999).lookup, OdometryLookup::kTooOld);
}

TEST(OdometryRing, InterpolatesYawAcrossPi) {
  OdometryRing ring(4);
  ASSERT_TRUE(ring.Push(Sample(0, 0.0, 3.0)));
  ASSERT_TRUE(ring.Push(Sample(100, 0.0, -3.0)));  // 0.283 rad further, across +pi
  const OdometryAt mid = ring.At(50);
  ASSERT_EQ(mid.lookup, OdometryLookup::kInterpolated);
  EXPECT_NEAR(std::abs(mid.pose.yaw_rad), std::numbers::pi, 1e-9);
}

TEST(OdometryRing, RejectsStampsThatDoNotIncrease) {
  OdometryRing ring(4);
  ASSERT_TRUE(ring.Push(Sample(100, 0.0)));
  EXPECT_FALSE(ring.Push(Sample(100, 1.0)));
  EXPECT_FALSE(ring.Push(Sample(50, 1.0)));
  EXPECT_EQ(ring.rejected(), 2U);
  EXPECT_EQ(ring.size(), 1U);
}

TEST(OdometryRing, OverwritesTheOldestWhenFull) {
  OdometryRing ring(4);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(ring.Push(Sample(i * 10, i)));
  EXPECT_EQ(ring.size(), 4U);
  EXPECT_EQ(ring.Oldest().stamp_ns, 60);
  EXPECT_EQ(ring.Newest().stamp_ns, 90);
  EXPECT_EQ(ring.At(55).lookup, OdometryLookup::kTooOld);
  const OdometryAt at = ring.At(75);
  ASSERT_EQ(at.lookup, OdometryLookup::kInterpolated);
  EXPECT_DOUBLE_EQ(at.pose.x_m, 7.5);
}

TEST(OdometryRing, BinarySearchMatchesLinearScan) {
  OdometryRing ring(64);
  std::mt19937 prng(42);
  std::uniform_int_distribution<int> gap(1, 40);
  std::vector<OdometrySample> all;
  std::int64_t stamp = 0;
  for (int i = 0; i < 200; ++i) {
    stamp += gap(prng);
    all.push_back(Sample(stamp, static_cast<double>(i)));
    ASSERT_TRUE(ring.Push(all.back()));
  }
  const std::size_t first = all.size() - 64;
  for (std::int64_t query = all[first].stamp_ns; query <= all.back().stamp_ns; ++query) {
    std::size_t j = first;
    while (all[j].stamp_ns < query) ++j;
    const Pose2D expected =
        all[j].stamp_ns == query ? all[j].pose : InterpolateOdometry(all[j - 1], all[j], query);
    const OdometryAt at = ring.At(query);
    ASSERT_NE(at.lookup, OdometryLookup::kTooOld) << query;
    EXPECT_EQ(at.pose, expected) << query;
  }
}

TEST(OdometryRing, ExtrapolatesAlongTheArc) {
  OdometrySample sample = Sample(0, 1.0);
  sample.linear_velocity_mps = 0.5;
  sample.angular_velocity_radps = 0.0;
  Pose2D straight = ExtrapolateOdometry(sample, 2'000'000'000);
  EXPECT_NEAR(straight.x_m, 2.0, 1e-12);
  EXPECT_NEAR(straight.y_m, 0.0, 1e-12);
  // Half a circle of radius 1 m: v = 1, w = 1, t = pi -> 2 m to the left, heading reversed.
  sample.pose = {};
  sample.linear_velocity_mps = 1.0;
  sample.angular_velocity_radps = 1.0;
  const Pose2D arc = ExtrapolateOdometry(sample, SecondsToNs(std::numbers::pi));
  EXPECT_NEAR(arc.x_m, 0.0, 1e-6);
  EXPECT_NEAR(arc.y_m, 2.0, 1e-6);
  EXPECT_NEAR(std::abs(arc.yaw_rad), std::numbers::pi, 1e-6);

  OdometryRing ring(4);
  ASSERT_TRUE(ring.Push(sample));
  const OdometryAt ahead = ring.Extrapolate(SecondsToNs(std::numbers::pi));
  ASSERT_EQ(ahead.lookup, OdometryLookup::kInterpolated);
  EXPECT_NEAR(ahead.pose.y_m, 2.0, 1e-6);
}

}  // namespace
}  // namespace doa::daemon
