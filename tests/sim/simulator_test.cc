#include "sim/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <numbers>

#include "tests/sim/sim_test_util.h"

namespace doa::sim {
namespace {

using testing::MakeNoiseFree;
using testing::ShortScenario;

std::unique_ptr<Simulator> Make(const Scenario& s, std::optional<std::uint64_t> seed = {}) {
  auto sim = Simulator::Create(s, seed);
  EXPECT_TRUE(sim.ok()) << sim.error().message;
  return std::move(*sim);
}

// Ray casting through the whole chain (simulated bytes → real parser and assembler) is exact:
// with noise off, every decoded range is the true distance rounded to the millimetre.
TEST(SimulatorTest, DecodedRangesAreTheNoiseFreeTrueRanges) {
  Scenario s = ShortScenario("eval-office", {{1.2, 6.0}, {2.5, 6.0}, {2.5, 4.0}});
  MakeNoiseFree(s);
  const RayCaster caster(s.world);
  auto sim = Make(s);
  auto frame = std::make_unique<SimFrame>();
  int frames = 0;
  std::size_t checked = 0;
  while (sim->Next(*frame) && frames < 40) {
    ++frames;
    const LaserScan& scan = frame->scan;
    ASSERT_GE(scan.beam_count, 1600U);
    // Each beam was sampled at its own time while the robot moved: recover that time from the
    // beam's position in the revolution, as the lidar model does.
    for (std::uint32_t i = 0; i < scan.beam_count; i += 7) {
      const double t_ns = static_cast<double>(scan.first_stamp_ns) +
                          static_cast<double>(scan.last_stamp_ns - scan.first_stamp_ns) * i /
                              static_cast<double>(scan.beam_count - 1);
      const Pose2D pose = sim->TruePoseAt(static_cast<std::int64_t>(t_ns));
      if (std::isinf(scan.range_m[i])) continue;
      ASSERT_TRUE(std::isfinite(scan.range_m[i])) << "beam " << i;
      const double yaw = pose.yaw_rad + static_cast<double>(scan.angle_rad[i]);
      const RayHit hit = caster.Cast({pose.x_m, pose.y_m}, {std::cos(yaw), std::sin(yaw)}, 30.0);
      ASSERT_TRUE(hit.hit);
      // Rounded to mm; the beam time recovered from its index is off by up to the lidar's
      // latency (0.5 ms) plus the packet interpolation: ≤ 0.3 mm at 0.3 m/s.
      EXPECT_NEAR(static_cast<double>(scan.range_m[i]), hit.range_m, 0.0005 + 0.0004)
          << "frame " << frames << " beam " << i;
      ++checked;
    }
  }
  EXPECT_EQ(frames, 40);
  EXPECT_GT(checked, 5000U);
}

// With every odometry error off the real integrator, fed the simulated 0x311 frames, follows
// the ground truth (relative to the start) to within the odometers' 1 mm quantisation.
TEST(SimulatorTest, NoiseFreeOdometryIntegratesBackToTheGroundTruth) {
  Scenario s =
      ShortScenario("eval-office", {{1.2, 6.0}, {2.5, 6.0}, {2.5, 2.5}, {2.5, 6.0}, {5.0, 6.0}});
  MakeNoiseFree(s);
  s.odometry.initial_left_mm = 2147480000;  // wraps past INT32_MAX on the way
  auto sim = Make(s);
  auto frame = std::make_unique<SimFrame>();
  ASSERT_TRUE(sim->Next(*frame));
  const Pose2D gt0 = frame->true_pose;
  const Pose2D odom0 = frame->odometry_pose;
  double worst_m = 0.0, worst_rad = 0.0;
  int frames = 1;
  while (sim->Next(*frame)) {
    ++frames;
    const Pose2D truth = Between(gt0, frame->true_pose);
    const Pose2D odom = Between(odom0, frame->odometry_pose);
    worst_m = std::max(worst_m, std::hypot(truth.x_m - odom.x_m, truth.y_m - odom.y_m));
    worst_rad = std::max(worst_rad, std::abs(NormalizeAngleRad(truth.yaw_rad - odom.yaw_rad)));
  }
  EXPECT_GT(frames, 200);
  EXPECT_LT(worst_m, 0.01);
  EXPECT_LT(worst_rad, 0.005);
}

// The systematic errors do show up: a 1 % scale error makes the odometry 1 % long.
TEST(SimulatorTest, OdometryScaleErrorStretchesTheTrajectory) {
  Scenario s = ShortScenario("eval-corridor-featureless-60m", {{2.0, 0.0}, {7.0, 0.0}});
  MakeNoiseFree(s);
  s.odometry.left_scale_error = 0.01;
  s.odometry.right_scale_error = 0.01;
  auto sim = Make(s);
  auto frame = std::make_unique<SimFrame>();
  ASSERT_TRUE(sim->Next(*frame));
  const Pose2D odom0 = frame->odometry_pose;
  Pose2D last;
  while (sim->Next(*frame)) last = Between(odom0, frame->odometry_pose);
  EXPECT_NEAR(last.x_m, 5.0 * 1.01, 0.005);
  EXPECT_NEAR(last.y_m, 0.0, 0.01);
}

TEST(SimulatorTest, SameSeedSameFramesOtherSeedOtherNoise) {
  const Scenario s = ShortScenario("eval-office", {{1.2, 6.0}, {3.0, 6.0}});
  auto a = Make(s), b = Make(s), c = Make(s, 77);
  EXPECT_EQ(a->seed(), s.seed);
  EXPECT_EQ(c->seed(), 77U);
  auto fa = std::make_unique<SimFrame>(), fb = std::make_unique<SimFrame>(),
       fc = std::make_unique<SimFrame>();
  int frames = 0, differing_beams = 0;
  while (a->Next(*fa)) {
    ASSERT_TRUE(b->Next(*fb));
    ASSERT_TRUE(c->Next(*fc));
    ++frames;
    ASSERT_EQ(fa->stamp_ns, fb->stamp_ns);
    ASSERT_EQ(fa->scan.beam_count, fb->scan.beam_count);
    for (std::uint32_t i = 0; i < fa->scan.beam_count; ++i) {
      ASSERT_EQ(std::memcmp(&fa->scan.range_m[i], &fb->scan.range_m[i], sizeof(float)), 0);
      differing_beams +=
          std::memcmp(&fa->scan.range_m[i], &fc->scan.range_m[i], sizeof(float)) != 0;
    }
    ASSERT_EQ(fa->odometry_pose, fb->odometry_pose);
    ASSERT_EQ(fa->true_pose, fb->true_pose);
  }
  EXPECT_FALSE(b->Next(*fb));
  EXPECT_GT(frames, 50);
  EXPECT_GT(differing_beams, frames * 500);
}

TEST(SimulatorTest, FramesComeAtTheLidarRateWithGroundTruthAtTheirStamp) {
  const Scenario s = ShortScenario("eval-office", {{1.2, 6.0}, {3.0, 6.0}});
  auto sim = Make(s);
  auto frame = std::make_unique<SimFrame>();
  std::int64_t previous = 0;
  int frames = 0;
  while (sim->Next(*frame)) {
    EXPECT_EQ(frame->index, static_cast<std::uint64_t>(frames));
    EXPECT_EQ(frame->stamp_ns, frame->scan.first_stamp_ns);
    EXPECT_GT(frame->scan.last_stamp_ns, frame->scan.first_stamp_ns);
    if (frames > 0) {
      EXPECT_NEAR(static_cast<double>(frame->stamp_ns - previous), 1e9 / 12.0, 2e6);
    }
    previous = frame->stamp_ns;
    EXPECT_EQ(frame->true_pose, sim->TruePoseAt(frame->stamp_ns));
    ++frames;
  }
  // 1.8 m at 0.3 m/s with acceleration, two 0.5 s dwells: about 8 s at 12 Hz.
  EXPECT_NEAR(frames, 12.0 * sim->duration_s(), 6.0);
  EXPECT_EQ(sim->stats().scans, static_cast<std::uint64_t>(frames));
  EXPECT_EQ(sim->stats().dropped_scans, 0U);
}

// The ground-truth label: 1 in the middle of the featureless corridor, 0 in the office.
TEST(SimulatorTest, LabelIsDegenerateInTheFeaturelessCorridorAndNotInTheOffice) {
  {
    auto scenario = LoadScenario("eval-corridor-featureless-60m");
    ASSERT_TRUE(scenario.ok());
    ASSERT_FALSE(scenario->regions.empty());
    const Region& middle = scenario->regions[0];
    EXPECT_EQ(middle.expect, "degenerate");
    Scenario s = ShortScenario("eval-corridor-featureless-60m", {{29.0, 0.0}, {31.0, 0.0}});
    auto sim = Make(s);
    auto frame = std::make_unique<SimFrame>();
    int frames = 0;
    while (sim->Next(*frame)) {
      ASSERT_TRUE(middle.Contains(frame->true_pose.x_m, frame->true_pose.y_m));
      EXPECT_TRUE(frame->degenerate) << "t=" << frame->stamp_ns;
      EXPECT_LT(frame->eigen_ratio, 0.01);
      EXPECT_GT(frame->label_returns, 500);
      ++frames;
    }
    EXPECT_GT(frames, 60);
  }
  {
    // Around the corridor and into room A.
    Scenario s = ShortScenario("eval-office", {{1.2, 6.0}, {2.5, 6.0}, {2.5, 4.0}}, 0.2);
    auto sim = Make(s);
    auto frame = std::make_unique<SimFrame>();
    int frames = 0;
    while (sim->Next(*frame)) {
      EXPECT_FALSE(frame->degenerate) << "ratio " << frame->eigen_ratio;
      ++frames;
    }
    EXPECT_GT(frames, 100);
  }
}

TEST(SimulatorTest, RejectsConfigurationsOutsideTheProtocol) {
  Scenario s = ShortScenario("eval-office", {{1.2, 6.0}, {3.0, 6.0}});
  s.lidar.points_per_second = 30000.0;  // 104 points per packet at 12 Hz
  auto too_many = Simulator::Create(s);
  ASSERT_FALSE(too_many.ok());
  EXPECT_NE(too_many.error().message.find("points per packet"), std::string::npos)
      << too_many.error().message;
  s = ShortScenario("eval-office", {{1.2, 6.0}, {3.0, 6.0}});
  s.lidar.baud = 115200.0;
  auto slow_link = Simulator::Create(s);
  ASSERT_FALSE(slow_link.ok());
  EXPECT_NE(slow_link.error().message.find("bit/s"), std::string::npos);
  s = ShortScenario("eval-office", {{1.2, 6.0}, {3.0, 6.0}});
  s.odometry.rate_hz = 0.0;
  EXPECT_FALSE(Simulator::Create(s).ok());
}

}  // namespace
}  // namespace doa::sim
