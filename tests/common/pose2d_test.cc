#include "common/pose2d.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace doa {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(NormalizeAngleTest, WrapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(NormalizeAngleRad(kPi), kPi);
  EXPECT_DOUBLE_EQ(NormalizeAngleRad(-kPi), kPi);
  EXPECT_NEAR(NormalizeAngleRad(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(NormalizeAngleRad(-5 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(NormalizeAngleRad(0.25), 0.25, 1e-15);
}

TEST(Pose2DTest, ComposeWithInverseIsIdentity) {
  std::mt19937 prng(42);
  std::uniform_real_distribution<double> coord(-10, 10);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int i = 0; i < 100; ++i) {
    const Pose2D a{coord(prng), coord(prng), angle(prng)};
    const Pose2D identity = Compose(a, Inverse(a));
    EXPECT_NEAR(identity.x_m, 0, 1e-12);
    EXPECT_NEAR(identity.y_m, 0, 1e-12);
    EXPECT_NEAR(identity.yaw_rad, 0, 1e-12);
  }
}

TEST(Pose2DTest, BetweenUndoesCompose) {
  const Pose2D a{1.0, 2.0, kPi / 2};
  const Pose2D delta{0.5, -0.25, 0.1};
  const Pose2D b = Compose(a, delta);
  EXPECT_NEAR(b.x_m, 1.25, 1e-12);
  EXPECT_NEAR(b.y_m, 2.5, 1e-12);
  const Pose2D back = Between(a, b);
  EXPECT_NEAR(back.x_m, delta.x_m, 1e-12);
  EXPECT_NEAR(back.y_m, delta.y_m, 1e-12);
  EXPECT_NEAR(back.yaw_rad, delta.yaw_rad, 1e-12);
}

TEST(Pose2DTest, InterpolateTakesShorterArc) {
  const Pose2D a{0, 0, kPi - 0.1};
  const Pose2D b{2, 0, -kPi + 0.1};
  const Pose2D mid = Interpolate(a, b, 0.5);
  EXPECT_NEAR(mid.x_m, 1.0, 1e-12);
  EXPECT_NEAR(std::abs(mid.yaw_rad), kPi, 1e-12);
}

}  // namespace
}  // namespace doa
