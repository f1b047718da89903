#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "tools/eval/ate_metric.h"
#include "tools/eval/detection_metric.h"

namespace doa::eval {
namespace {

// A curvy ground truth at 100 Hz: 60 s along a sine.
Trajectory Curve() {
  Trajectory gt;
  for (int i = 0; i <= 6000; ++i) {
    const double t = i * 0.01;
    const double x = 0.3 * t;
    const double y = 2.0 * std::sin(0.1 * t);
    const double yaw = std::atan2(0.2 * std::cos(0.1 * t), 0.3);
    gt.push_back({1000.0 + t, {x, y, yaw}});
  }
  return gt;
}

Trajectory Sample(const Trajectory& gt, int every, double stamp_offset_s = 0.0) {
  Trajectory out;
  for (std::size_t i = 0; i < gt.size(); i += static_cast<std::size_t>(every)) {
    out.push_back({gt[i].stamp_s + stamp_offset_s, gt[i].pose});
  }
  return out;
}

TEST(AteTest, PerfectEstimateHasNoError) {
  const Trajectory gt = Curve();
  auto r = EvaluateAte(Sample(gt, 8), gt);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->unmatched, 0U);
  EXPECT_LT(r->shared_start.rmse_m, 1e-9);
  EXPECT_LT(r->aligned.rmse_m, 1e-9);
  EXPECT_LT(r->rpe_rmse_m, 1e-9);
  EXPECT_NEAR(r->path_length_m, 19.0, 1.0);
}

TEST(AteTest, RigidlyMovedEstimateIsExactAfterEitherAlignment) {
  const Trajectory gt = Curve();
  Trajectory est = Sample(gt, 8);
  const Pose2D moved{5.0, -3.0, 0.7};  // e.g. the odometry frame of a filter
  for (StampedPose& p : est) p.pose = Compose(moved, p.pose);
  auto r = EvaluateAte(est, gt);
  ASSERT_TRUE(r.ok());
  EXPECT_LT(r->shared_start.rmse_m, 1e-9);
  EXPECT_LT(r->aligned.rmse_m, 1e-9);
  const Pose2D back = Compose(r->alignment, moved);
  EXPECT_NEAR(back.x_m, 0.0, 1e-9);
  EXPECT_NEAR(back.yaw_rad, 0.0, 1e-9);
  EXPECT_LT(r->rpe_rmse_m, 1e-9);
}

// A filter that loses 10 % of the distance along a straight corridor: known errors.
TEST(AteTest, ShortenedCorridorErrorsAreKnown) {
  Trajectory gt, est;
  for (int i = 0; i <= 1000; ++i) {
    const double x = 0.05 * i;  // 50 m
    gt.push_back({i * 0.1, {x, 0.0, 0.0}});
    est.push_back({i * 0.1, {0.9 * x, 0.0, 0.0}});
  }
  auto r = EvaluateAte(est, gt);
  ASSERT_TRUE(r.ok());
  // Shared start: error 0.1·x, RMSE of a linear ramp = 5 / √3 (plus the discrete sum).
  EXPECT_NEAR(r->shared_start.max_m, 5.0, 1e-9);
  EXPECT_NEAR(r->shared_start.max_x_m, 5.0, 1e-9);
  EXPECT_NEAR(r->shared_start.max_y_m, 0.0, 1e-12);
  EXPECT_NEAR(r->shared_start.rmse_m, 5.0 / std::sqrt(3.0), 0.01);
  // Aligned: the best rigid fit centres the ramp, errors ±2.5 m.
  EXPECT_NEAR(r->aligned.max_m, 2.5, 1e-6);
  EXPECT_LT(r->aligned.rmse_m, r->shared_start.rmse_m);
  // RPE over 1 m: 0.1 m.
  EXPECT_NEAR(r->rpe_rmse_m, 0.1, 0.006);  // pairs span 1.00 or 1.05 m
  EXPECT_GT(r->rpe_pairs, 900U);
}

TEST(AteTest, FitSe2RecoversATransformOfNoisyPoints) {
  std::mt19937 prng(42);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::uniform_real_distribution<double> coord(-10.0, 10.0);
  const Pose2D t{1.5, -2.0, -2.5};
  std::vector<Pose2D> a, b;
  for (int i = 0; i < 500; ++i) {
    const Pose2D p{coord(prng), coord(prng), 0.0};
    a.push_back(p);
    Pose2D q = Compose(t, p);
    q.x_m += noise(prng);
    q.y_m += noise(prng);
    b.push_back(q);
  }
  const Pose2D fit = FitSe2(a, b);
  EXPECT_NEAR(fit.x_m, t.x_m, 0.005);
  EXPECT_NEAR(fit.y_m, t.y_m, 0.005);
  EXPECT_NEAR(fit.yaw_rad, t.yaw_rad, 0.001);
}

TEST(AteTest, AssociationInterpolatesAndCountsPosesWithoutGroundTruth) {
  const Trajectory gt = Curve();
  Trajectory est(1, StampedPose{gt.front().stamp_s - 1.0, gt.front().pose});  // before it
  for (const StampedPose& p : Sample(gt, 10, 0.005)) est.push_back(p);        // between samples
  est.push_back(StampedPose{gt.back().stamp_s + 5.0, gt.back().pose});        // after it
  auto r = EvaluateAte(est, gt);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->unmatched, 2U);
  // The pose at t + 5 ms is compared with the interpolated truth there: a few mm apart.
  EXPECT_LT(r->shared_start.max_m, 0.003);
  Pose2D at;
  ASSERT_TRUE(GroundTruthAt(gt, gt[10].stamp_s + 0.005, AteOptions{}, at));
  EXPECT_NEAR(at.x_m, 0.5 * (gt[10].pose.x_m + gt[11].pose.x_m), 1e-12);
  // Beyond a ground-truth gap only the nearest sample within max_dt counts.
  Trajectory sparse(2);
  sparse[1].stamp_s = 1.0;
  sparse[1].pose.x_m = 1.0;
  EXPECT_TRUE(GroundTruthAt(sparse, 0.01, AteOptions{}, at));
  EXPECT_DOUBLE_EQ(at.x_m, 0.0);
  EXPECT_FALSE(GroundTruthAt(sparse, 0.5, AteOptions{}, at));
  const Trajectory lonely(1, StampedPose{50.0, Pose2D{}});
  EXPECT_FALSE(EvaluateAte(lonely, gt).ok());
}

TEST(DetectionTest, CountsTheConfusionMatrixAgainstTheNearestLabel) {
  std::vector<LabelPoint> labels;
  for (int i = 0; i < 100; ++i) {
    labels.push_back({i * 83'333'333LL, i >= 50});  // second half degenerate
  }
  std::vector<FactorRow> factors;
  for (int i = 0; i < 100; i += 2) {
    const bool high = i >= 40;  // 5 early false positives: rows 40..48
    factors.push_back({i * 83'333'333LL + 1000, high ? 0.9 : 0.1});
  }
  factors.push_back({200 * 83'333'333LL, 0.9});  // long after the last label
  const DetectionResult r = EvaluateDetection(factors, labels);
  EXPECT_EQ(r.matched, 50U);
  EXPECT_EQ(r.unmatched, 1U);
  EXPECT_EQ(r.true_positive, 25U);
  EXPECT_EQ(r.false_positive, 5U);
  EXPECT_EQ(r.true_negative, 20U);
  EXPECT_EQ(r.false_negative, 0U);
  EXPECT_DOUBLE_EQ(r.success_ratio(), 0.9);
  DetectionOptions strict;
  strict.threshold = 0.95;
  EXPECT_EQ(EvaluateDetection(factors, labels, strict).true_positive, 0U);
}

TEST(DetectionTest, ParsesFactorCsvAndNamesBadLines) {
  auto rows = ParseFactorCsv("t,a,source\n1700000001.517165,0.250000,off\n12.5,1\n", "f.csv");
  ASSERT_TRUE(rows.ok()) << rows.error().message;
  ASSERT_EQ(rows->size(), 2U);
  EXPECT_EQ((*rows)[0].stamp_ns, 1700000001517165000LL);
  EXPECT_DOUBLE_EQ((*rows)[0].factor, 0.25);
  auto bad = ParseFactorCsv("t,a\n1.0,high\n", "f.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("f.csv:2: a is not a number"), std::string::npos);
}

}  // namespace
}  // namespace doa::eval
