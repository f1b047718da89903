#include "sim/degeneracy_label.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace doa::sim {
namespace {

TEST(DegeneracyLabelTest, CorridorWallsAloneAreDegenerate) {
  InformationAccumulator info;
  for (int i = 0; i < 800; ++i) info.Add({0.0, i % 2 == 0 ? 1.0 : -1.0});
  const RevolutionLabel label = info.Label(LabelConfig{});
  EXPECT_TRUE(label.degenerate);
  EXPECT_DOUBLE_EQ(label.eigen_ratio, 0.0);
  EXPECT_EQ(label.returns, 800);
}

TEST(DegeneracyLabelTest, SquareRoomIsWellConstrained) {
  InformationAccumulator info;
  for (int i = 0; i < 400; ++i) {
    info.Add({1.0, 0.0});
    info.Add({0.0, -1.0});
  }
  const RevolutionLabel label = info.Label(LabelConfig{});
  EXPECT_FALSE(label.degenerate);
  EXPECT_NEAR(label.eigen_ratio, 1.0, 1e-12);
}

TEST(DegeneracyLabelTest, RatioIsRotationInvariantAndThresholded) {
  // 1000 normals along one direction, k along the perpendicular: ratio k/1000 whatever the
  // orientation of the corridor.
  for (const double yaw : {0.0, 0.3, 1.2}) {
    InformationAccumulator info;
    const Vec2 along{std::cos(yaw), std::sin(yaw)};
    const Vec2 across{-along.y, along.x};
    for (int i = 0; i < 1000; ++i) info.Add(across);
    for (int i = 0; i < 40; ++i) info.Add(along);
    LabelConfig config;
    config.eigen_ratio_threshold = 0.05;
    const RevolutionLabel label = info.Label(config);
    EXPECT_NEAR(label.eigen_ratio, 0.04, 1e-12);
    EXPECT_TRUE(label.degenerate);
    config.eigen_ratio_threshold = 0.03;
    EXPECT_FALSE(info.Label(config).degenerate);
  }
}

TEST(DegeneracyLabelTest, TooFewReturnsAreDegenerate) {
  InformationAccumulator info;
  for (int i = 0; i < 5; ++i) {
    info.Add({1.0, 0.0});
    info.Add({0.0, 1.0});
  }
  EXPECT_TRUE(info.Label(LabelConfig{}).degenerate);
  EXPECT_TRUE(InformationAccumulator().Label(LabelConfig{}).degenerate);
}

}  // namespace
}  // namespace doa::sim
