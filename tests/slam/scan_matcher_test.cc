#include "slam/scan_matcher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "slam/scan_registration.h"
#include "tests/support/synthetic_world.h"

namespace doa::slam {
namespace {

using testing::MakeScan;
using testing::RoomWorld;

constexpr double kDeg = std::numbers::pi / 180.0;

// Builds a map of the room from a few scans at known poses.
void BuildRoomMap(OccupancyGrid& map, const FilterConfig& config) {
  const auto world = RoomWorld();
  for (const Pose2D& p : {Pose2D{0, 0, 0}, Pose2D{-1.5, -1.0, 0.5}, Pose2D{2.0, -0.5, -1.0},
                          Pose2D{-3.5, -2.0, 2.0}, Pose2D{3.5, 0.0, 3.0}}) {
    const LaserScan scan = MakeScan(world, p, 720);
    RegistrationBeams beams;
    PrepareRegistrationBeams(scan, ResolveRangeLimits(config, scan), true, false, 0.05, beams);
    RegisterScan(map, beams, p);
  }
}

::testing::AssertionResult IsNearly(const Pose2D& actual, const Pose2D& expected, double tol_m,
                                    double tol_rad) {
  const double dt = std::hypot(actual.x_m - expected.x_m, actual.y_m - expected.y_m);
  const double da = std::abs(NormalizeAngleRad(actual.yaw_rad - expected.yaw_rad));
  if (dt <= tol_m && da <= tol_rad) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "actual (" << actual.x_m << ", " << actual.y_m << ", " << actual.yaw_rad
         << ") expected (" << expected.x_m << ", " << expected.y_m << ", " << expected.yaw_rad
         << "): off by " << dt << " m, " << da / kDeg << " deg";
}

class ScanMatcherTest : public ::testing::Test {
 protected:
  ScanMatcherTest() : map_(pool_, 0.05), matcher_(config_.matcher, Pose2D{}) {
    BuildRoomMap(map_, config_);
  }
  FilterConfig config_;
  TilePool pool_;
  OccupancyGrid map_;
  ScanMatcher matcher_;
};

TEST_F(ScanMatcherTest, RecoversTranslationAndRotationOffsets) {
  const Pose2D truth{0.7, -0.4, 0.3};
  std::mt19937 prng(42);
  const LaserScan scan = MakeScan(RoomWorld(), truth, 360, 2.0 * std::numbers::pi, 0.01, &prng);
  BeamSet beams;
  PrepareMatchBeams(scan, ResolveRangeLimits(config_, scan), 0.05, std::sqrt(2.0), 1, beams);
  for (const Pose2D& offset : {Pose2D{0.12, 0.0, 0.0}, Pose2D{0.0, -0.15, 0.0},
                               Pose2D{0.0, 0.0, 4 * kDeg}, Pose2D{-0.1, 0.08, -3 * kDeg}}) {
    const Pose2D initial{truth.x_m + offset.x_m, truth.y_m + offset.y_m,
                         truth.yaw_rad + offset.yaw_rad};
    Pose2D best;
    int evaluations = 0;
    const double score = matcher_.Optimize(map_, beams, initial, best, &evaluations);
    EXPECT_TRUE(IsNearly(best, truth, 0.05, 0.5 * kDeg))
        << "from offset " << offset.x_m << ", " << offset.y_m << ", " << offset.yaw_rad;
    EXPECT_GT(score, 0.8 * beams.count);
    EXPECT_GT(evaluations, 30);
  }
}

TEST_F(ScanMatcherTest, ScoreIsHighestNearTheTruth) {
  const Pose2D truth{-1.0, 0.5, -0.2};
  const LaserScan scan = MakeScan(RoomWorld(), truth, 360);
  BeamSet beams;
  PrepareMatchBeams(scan, ResolveRangeLimits(config_, scan), 0.05, std::sqrt(2.0), 1, beams);
  const double at_truth = matcher_.Score(map_, beams, truth);
  EXPECT_GT(at_truth, matcher_.Score(map_, beams, {truth.x_m + 0.1, truth.y_m, truth.yaw_rad}));
  EXPECT_GT(at_truth, matcher_.Score(map_, beams, {truth.x_m, truth.y_m, truth.yaw_rad + 0.05}));
  // The likelihood is −d²/lsigma per matched beam: close to 0 at the truth, lower away from it.
  const ScoreAndLikelihood good = matcher_.LikelihoodAndScore(map_, beams, truth);
  const ScoreAndLikelihood bad =
      matcher_.LikelihoodAndScore(map_, beams, {truth.x_m + 0.3, truth.y_m, truth.yaw_rad});
  EXPECT_GT(good.likelihood, bad.likelihood);
  EXPECT_NEAR(good.score, at_truth, 1e-12);
}

TEST_F(ScanMatcherTest, UnknownMapScoresZero) {
  TilePool pool;
  OccupancyGrid empty(pool, 0.05);
  const LaserScan scan = MakeScan(RoomWorld(), {}, 90);
  BeamSet beams;
  PrepareMatchBeams(scan, ResolveRangeLimits(config_, scan), 0.05, std::sqrt(2.0), 1, beams);
  EXPECT_EQ(matcher_.Score(empty, beams, {}), 0.0);
  const ScoreAndLikelihood l = matcher_.LikelihoodAndScore(empty, beams, {});
  EXPECT_DOUBLE_EQ(l.likelihood, beams.count * (-0.5 / config_.matcher.lsigma));
}

TEST_F(ScanMatcherTest, BeamStepDecimates) {
  const LaserScan scan = MakeScan(RoomWorld(), {}, 360);
  BeamSet all;
  BeamSet quarter;
  PrepareMatchBeams(scan, ResolveRangeLimits(config_, scan), 0.05, std::sqrt(2.0), 1, all);
  PrepareMatchBeams(scan, ResolveRangeLimits(config_, scan), 0.05, std::sqrt(2.0), 4, quarter);
  EXPECT_EQ(all.count, 360U);
  EXPECT_EQ(quarter.count, 90U);
}

TEST(ScanMatcherCorridor, HessianIsFlatAlongTheCorridor) {
  FilterConfig config;
  config.matcher.compute_hessian = true;
  TilePool pool;
  OccupancyGrid map(pool, 0.05);
  const auto world = testing::CorridorWorld();
  for (double x : {-2.0, 0.0, 2.0}) {
    const LaserScan scan = MakeScan(world, {x, 0.0, 0.0}, 720);
    RegistrationBeams beams;
    PrepareRegistrationBeams(scan, ResolveRangeLimits(config, scan), false, false, 0.05, beams);
    RegisterScan(map, beams, {x, 0.0, 0.0});
  }
  const LaserScan scan = MakeScan(world, {0.3, 0.1, 0.0}, 360);
  BeamSet beams;
  PrepareMatchBeams(scan, ResolveRangeLimits(config, scan), 0.05, std::sqrt(2.0), 1, beams);
  const ScanMatcher matcher(config.matcher, Pose2D{});
  const Eigen::Matrix3d h = matcher.CostHessian(map, beams, {0.3, 0.1, 0.0});
  // Across the corridor the cost is curved; along it, nearly flat.
  EXPECT_GT(h(1, 1), 5.0 * std::abs(h(0, 0))) << h;
}

}  // namespace
}  // namespace doa::slam
