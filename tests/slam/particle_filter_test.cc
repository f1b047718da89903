#include "slam/particle_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/monotonic_clock.h"
#include "slam/fusion.h"
#include "slam/operating_point.h"
#include "tests/support/synthetic_world.h"

namespace doa::slam {
namespace {

using testing::MakeScan;
using testing::RoomWorld;

// A small loop in the room; odometry drifts (scaled 3 % and a yaw bias) so matching matters.
struct Drive {
  std::vector<Pose2D> truth;
  std::vector<Pose2D> odometry;
  std::vector<LaserScan> scans;
};

Drive MakeDrive(int steps) {
  Drive d;
  std::mt19937 prng(42);
  const auto world = RoomWorld();
  Pose2D odom{0.0, -1.5, 0.0};
  Pose2D truth = odom;
  for (int i = 0; i < steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const Pose2D step{0.08, 0.0, 2.0 * std::numbers::pi / steps * (t < 0.1 ? 0.0 : 1.1)};
    if (i > 0) {
      truth = Compose(truth, step);
      odom = Compose(odom, {step.x_m * 1.03, 0.0, step.yaw_rad + 0.004});
    }
    d.truth.push_back(truth);
    d.odometry.push_back(odom);
    d.scans.push_back(MakeScan(world, truth, 180, std::numbers::pi, 0.01, &prng,
                               static_cast<std::int64_t>(i) * 100'000'000));
  }
  return d;
}

FilterConfig SmallConfig() {
  FilterConfig c;
  c.particles = 8;
  c.linear_update_m = 0.2;
  c.angular_update_rad = 0.2;
  return c;
}

Trajectory RunFilter(const Drive& d, const FilterConfig& config, std::uint64_t seed,
                     DegeneracySource& source) {
  ParticleFilter filter(config, seed);
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    filter.ProcessReading(d.scans[i], d.odometry[i], source);
  }
  return filter.BestTrajectory();
}

TEST(ParticleFilter, TracksTheDriveBetterThanOdometry) {
  const Drive d = MakeDrive(60);
  OffSource off;
  const Trajectory t = RunFilter(d, SmallConfig(), 42, off);
  ASSERT_EQ(t.size(), d.scans.size());
  // Relative to the start (the filter's frame is the first odometry pose = the first truth).
  const Pose2D end_truth = d.truth.back();
  const double filter_error =
      std::hypot(t.back().pose.x_m - end_truth.x_m, t.back().pose.y_m - end_truth.y_m);
  const double odom_error =
      std::hypot(d.odometry.back().x_m - end_truth.x_m, d.odometry.back().y_m - end_truth.y_m);
  EXPECT_LT(filter_error, 0.1) << "odometry error " << odom_error;
  EXPECT_LT(filter_error, 0.5 * odom_error);
}

TEST(ParticleFilter, SameSeedSameTrajectoryAnyWorkerCount) {
  const Drive d = MakeDrive(40);
  OffSource off;
  FilterConfig config = SmallConfig();
  const Trajectory a = RunFilter(d, config, 7, off);
  const Trajectory b = RunFilter(d, config, 7, off);
  config.worker_threads = 3;
  const Trajectory c = RunFilter(d, config, 7, off);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pose, b[i].pose) << i;
    EXPECT_EQ(a[i].pose, c[i].pose) << i;  // bit-identical with workers
  }
  const Trajectory other = RunFilter(d, SmallConfig(), 8, off);
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) differs = differs || !(a[i].pose == other[i].pose);
  EXPECT_TRUE(differs) << "a different seed should give a different sample path";
}

TEST(ParticleFilter, TwoPhaseUpdateExposesMotionAndMatchedClouds) {
  const Drive d = MakeDrive(30);
  ParticleFilter filter(SmallConfig(), 1);
  EXPECT_FALSE(filter.AddReading(d.scans[0], d.odometry[0]));  // first scan: registration only
  int updates = 0;
  for (std::size_t i = 1; i < d.scans.size(); ++i) {
    if (!filter.AddReading(d.scans[i], d.odometry[i])) continue;
    ASSERT_TRUE(filter.HasPendingUpdate());
    const UpdateRecord& r = filter.PendingUpdate();
    EXPECT_EQ(r.particles.size(), 8U);
    EXPECT_EQ(r.update_index, static_cast<std::uint64_t>(updates));
    EXPECT_EQ(r.reading_index, i);
    EXPECT_GT(r.beams_used, 100U);
    const CloudCentroids c = ComputeCentroids(r.particles);
    EXPECT_NEAR(c.g_u.x(), r.g_u.x(), 1e-12);
    for (const ParticleRecord& p : r.particles) EXPECT_GT(p.match_score, 50.0);
    const UpdateOutcome out = filter.CompleteUpdate(0.0);
    EXPECT_FALSE(filter.HasPendingUpdate());
    EXPECT_EQ(out.chosen_poses.size(), 8U);
    EXPECT_EQ(out.fused_chosen, 0U);
    EXPECT_GE(out.neff, 1.0);
    EXPECT_LE(out.neff, 8.0 + 1e-9);
    for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(out.chosen_poses[k], r.particles[k].matched_pose);
    ++updates;
  }
  EXPECT_GT(updates, 5);
  EXPECT_EQ(filter.Stats().updates, static_cast<std::uint64_t>(updates));
}

TEST(ParticleFilter, ZeroFactorIsExactlyOff) {
  const Drive d = MakeDrive(40);
  OffSource off;
  struct Zero final : DegeneracySource {
    double FactorFor(const UpdateRecord&) override { return 0.0; }
    std::string_view Name() const override { return "zero"; }
  } zero;
  const Trajectory a = RunFilter(d, SmallConfig(), 3, off);
  const Trajectory b = RunFilter(d, SmallConfig(), 3, zero);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].pose, b[i].pose);
}

// The dead band d: a ≤ d is exactly GMapping (the same trajectory as a = 0), a above it is
// applied as (a − d)/(1 − d), so a = 1 stays 1 and the fusion the outcome reports is that factor.
TEST(ParticleFilter, FactorDeadBandIsExactlyOffBelowItAndRescalesAbove) {
  const Drive d = MakeDrive(40);
  FilterConfig config = SmallConfig();
  config.fusion_factor_deadband = 0.5;  // (0.75 − 0.5)/(1 − 0.5) = 0.5 exactly in binary
  OffSource off;
  struct Constant final : DegeneracySource {
    explicit Constant(double value) : factor(value) {}
    double FactorFor(const UpdateRecord&) override { return factor; }
    std::string_view Name() const override { return "constant"; }
    double factor;
  } below(0.49);
  const Trajectory reference = RunFilter(d, SmallConfig(), 3, off);
  const Trajectory dead = RunFilter(d, config, 3, below);
  ASSERT_EQ(reference.size(), dead.size());
  for (std::size_t i = 0; i < dead.size(); ++i) EXPECT_EQ(reference[i].pose, dead[i].pose);

  ParticleFilter banded(config, 5);
  ParticleFilter plain(SmallConfig(), 5);
  int updates = 0;
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    const bool triggered = banded.AddReading(d.scans[i], d.odometry[i]);
    ASSERT_EQ(triggered, plain.AddReading(d.scans[i], d.odometry[i]));
    if (!triggered) continue;
    const UpdateOutcome a = banded.CompleteUpdate(0.75);
    const UpdateOutcome b = plain.CompleteUpdate(0.5);
    EXPECT_EQ(a.degeneracy_factor, 0.75);
    EXPECT_EQ(a.fused_factor, 0.5);
    ASSERT_EQ(a.chosen_poses.size(), b.chosen_poses.size());
    for (std::size_t k = 0; k < a.chosen_poses.size(); ++k) {
      EXPECT_EQ(a.chosen_poses[k], b.chosen_poses[k]);
    }
    ++updates;
  }
  EXPECT_GT(updates, 3);
}

TEST(ParticleFilter, FullFactorTakesOnlyTheFusedOrTheMatchedPose) {
  const Drive d = MakeDrive(30);
  FilterConfig config = SmallConfig();
  config.fusion_score_tolerance = 0.0;  // the strict "better of the two"
  ParticleFilter filter(config, 5);
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    if (!filter.AddReading(d.scans[i], d.odometry[i])) continue;
    const UpdateRecord& r = filter.PendingUpdate();
    std::vector<ParticleRecord> before(r.particles.begin(), r.particles.end());
    const Eigen::Vector2d shift = r.g_u - r.g_z;
    const UpdateOutcome out = filter.CompleteUpdate(1.0);
    EXPECT_NEAR((out.g_c - r.g_u).norm(), 0.0, 1e-9);  // a = 1: g_c = g_u (eq. 12)
    for (std::size_t k = 0; k < before.size(); ++k) {
      const Pose2D& z = before[k].matched_pose;
      const Pose2D c{z.x_m + shift.x(), z.y_m + shift.y(), z.yaw_rad};
      EXPECT_TRUE(out.chosen_poses[k] == z || out.chosen_poses[k] == c);
    }
  }
}

// Scores are sums of exp(−d²/σ) ≥ 0, so τ = 1 keeps every fused pose and τ = 0 with a = 0
// keeps none: the tolerance decides between exactly these two poses.
TEST(ParticleFilter, ScoreToleranceOneKeepsEveryFusedPose) {
  const Drive d = MakeDrive(30);
  FilterConfig config = SmallConfig();
  config.fusion_score_tolerance = 1.0;
  ParticleFilter filter(config, 5);
  int updates_with_shift = 0;
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    if (!filter.AddReading(d.scans[i], d.odometry[i])) continue;
    const UpdateRecord& r = filter.PendingUpdate();
    std::vector<ParticleRecord> before(r.particles.begin(), r.particles.end());
    const Eigen::Vector2d shift = 0.5 * (r.g_u - r.g_z);
    const UpdateOutcome out = filter.CompleteUpdate(0.5);
    if (shift.norm() == 0.0) continue;
    ++updates_with_shift;
    EXPECT_EQ(out.fused_chosen, before.size());
    for (std::size_t k = 0; k < before.size(); ++k) {
      const Pose2D& z = before[k].matched_pose;
      EXPECT_NEAR(out.chosen_poses[k].x_m, z.x_m + shift.x(), 1e-12);
      EXPECT_NEAR(out.chosen_poses[k].y_m, z.y_m + shift.y(), 1e-12);
      EXPECT_EQ(out.chosen_poses[k].yaw_rad, z.yaw_rad);
    }
  }
  EXPECT_GT(updates_with_shift, 3);
}

// Tempered weights: the scan's log-likelihood counts (1 − a). At a = 1 the update leaves the
// normalised weights exactly as they were before it (the scan has no say); untempered, the
// same update changes them.
TEST(ParticleFilter, FullFactorLeavesTemperedWeightsUnchanged) {
  const Drive d = MakeDrive(30);
  for (const bool temper : {true, false}) {
    FilterConfig config = SmallConfig();
    config.temper_likelihood = temper;
    config.resample_threshold = 0.0;  // never resample: compare weights across the update
    ParticleFilter filter(config, 5);
    int updates = 0;
    int weights_changed = 0;
    for (std::size_t i = 0; i < d.scans.size(); ++i) {
      if (!filter.AddReading(d.scans[i], d.odometry[i])) continue;
      const UpdateRecord& r = filter.PendingUpdate();
      const std::vector<double> prior(r.prior_weights.begin(), r.prior_weights.end());
      const double prior_neff = r.prior_neff;
      const UpdateOutcome out = filter.CompleteUpdate(1.0);
      ASSERT_EQ(out.weights.size(), prior.size());
      bool changed = false;
      for (std::size_t k = 0; k < prior.size(); ++k) changed |= out.weights[k] != prior[k];
      if (temper) {
        EXPECT_FALSE(changed) << "update " << updates;
        EXPECT_EQ(out.neff, prior_neff);
      }
      weights_changed += changed ? 1 : 0;
      ++updates;
    }
    EXPECT_GT(updates, 5);
    if (!temper) {
      EXPECT_GT(weights_changed, updates / 2) << "the untempered scan must count";
    }
  }
}

// The operating point (beam selection, thinned rays, directional fusion) still tracks the room
// drive, and with a = 0 it is GMapping with the same beams whatever the fusion mode.
TEST(ParticleFilter, OperatingPointTracksTheDriveAndZeroFactorIsExactlyOff) {
  const Drive d = MakeDrive(60);
  FilterConfig config = SmallConfig();
  config.beams = OperatingPoint().beams;
  config.fusion = FusionMode::kDegenerateDirection;
  OffSource off;
  const Trajectory t = RunFilter(d, config, 42, off);
  const Pose2D end_truth = d.truth.back();
  EXPECT_LT(std::hypot(t.back().pose.x_m - end_truth.x_m, t.back().pose.y_m - end_truth.y_m), 0.1);
  config.fusion = FusionMode::kCentroidShift;
  const Trajectory centroid = RunFilter(d, config, 42, off);
  ASSERT_EQ(t.size(), centroid.size());
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_EQ(t[i].pose, centroid[i].pose) << i;
}

// A featureless corridor driven with odometry that overestimates the distance by 3 %: GMapping
// (a = 0) stagnates — the matcher slides each particle back toward the walls it has mapped —
// while the directional fusion at a = 1 keeps the odometry's along-axis motion and the scan's
// lateral position and heading, so its error is the odometry's along the axis only.
TEST(ParticleFilter, DirectionalFusionHoldsAFeaturelessCorridorAtTheOdometrysAlongAxisError) {
  const auto world = testing::CorridorWorld();
  std::mt19937 prng(7);
  std::vector<Pose2D> truth, odometry;
  std::vector<LaserScan> scans;
  Pose2D odom{-8.0, 0.3, 0.0};
  Pose2D pose = odom;
  for (int i = 0; i < 120; ++i) {
    if (i > 0) {
      pose = Compose(pose, {0.05, 0.0, 0.0});
      odom = Compose(odom, {0.05 * 1.03, 0.0, 0.002});  // scale error and a yaw drift
    }
    truth.push_back(pose);
    odometry.push_back(odom);
    LaserScan scan = MakeScan(world, pose, 720, 2.0 * std::numbers::pi, 0.005, &prng,
                              static_cast<std::int64_t>(i) * 100'000'000);
    scan.max_range_m = 8.0F;  // the walls' ends stay out of sight
    for (std::uint32_t b = 0; b < scan.beam_count; ++b) {
      if (scan.range_m[b] > 7.9F) scan.range_m[b] = kNoReturnRange;
    }
    scans.push_back(scan);
  }
  struct Constant final : DegeneracySource {
    explicit Constant(double v) : a(v) {}
    double FactorFor(const UpdateRecord&) override { return a; }
    std::string_view Name() const override { return "constant"; }
    double a;
  };
  FilterConfig config = OperatingPoint();
  config.particles = 10;
  // Every fused pose kept (τ = 1): the fusion itself, apart from the acceptance rule. With the
  // default τ this corridor's hard 8 m visibility edge makes 5 % of the fused poses score more
  // than 3 % below p_z, and those particles keep the matcher's slide (checked below).
  config.fusion_score_tolerance = 1.0;
  auto run = [&](double a) {
    Constant source(a);
    ParticleFilter filter(config, 3);
    for (std::size_t i = 0; i < scans.size(); ++i)
      filter.ProcessReading(scans[i], odometry[i], source);
    return filter.BestTrajectory().back().pose;
  };
  // Shared start: the filter's frame starts at the first odometry pose = the first true pose.
  const double travelled = truth.back().x_m - truth.front().x_m;
  const Pose2D fused = run(1.0);
  const double odometry_along = 0.03 * travelled;
  EXPECT_NEAR(fused.x_m - truth.back().x_m, odometry_along, 0.06);
  EXPECT_LT(std::abs(fused.y_m - truth.back().y_m), 0.03) << "the scan keeps the lateral position";
  EXPECT_LT(std::abs(NormalizeAngleRad(fused.yaw_rad)), 0.02) << "and the heading";
  const Pose2D gmapping = run(0.0);
  EXPECT_LT(gmapping.x_m - truth.back().x_m, -0.5 * travelled) << "GMapping stagnates";
  config.fusion_score_tolerance = OperatingPoint().fusion_score_tolerance;
  // With the acceptance rule the particles whose fused pose scores > 3 % below p_z keep the
  // slide: at the shipped beam selection (every usable beam sampled by normal direction) this
  // synthetic corridor's hard visibility edge costs 1.23 m of 5.95 m, still a quarter of
  // GMapping's loss. (The simulator's featureless corridor, with the same rule: 0.15 m over
  // 60 m, nn/train/README.md "Results".)
  const Pose2D accepted = run(1.0);
  EXPECT_LT(std::abs(accepted.x_m - truth.back().x_m), 0.25 * travelled);
}

TEST(ParticleFilter, OnePosePerReadingAndBackwardStampsCounted) {
  Drive d = MakeDrive(20);
  std::swap(d.scans[5].first_stamp_ns, d.scans[6].first_stamp_ns);
  ParticleFilter filter(SmallConfig(), 1);
  OffSource off;
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    filter.ProcessReading(d.scans[i], d.odometry[i], off);
  }
  const Trajectory t = filter.BestTrajectory();
  ASSERT_EQ(t.size(), 20U);
  EXPECT_EQ(filter.Stats().stamps_backwards, 1U);
  EXPECT_EQ(t[5].stamp_s, NsToSeconds(d.scans[5].first_stamp_ns));
}

TEST(ParticleFilter, CreateRejectsBadConfig) {
  FilterConfig c;
  c.matcher.sigma = -1.0;
  auto f = ParticleFilter::Create(c, 1);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("matcher.sigma"), std::string::npos) << f.error().message;
}

}  // namespace
}  // namespace doa::slam
