#include "drivers/can_odom/wheel_odometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "drivers/can_odom/agilex_frames.h"
#include "drivers/can_odom/agilex_protocol.h"

namespace doa::can_odom {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::int64_t kFramePeriodNs = 20'000'000;  // 0x311 at 50 Hz

// Drives both wheels at constant speeds for `frames` frames through the real encoder/decoder.
void Drive(WheelOdometryIntegrator& integrator, AgilexV2Protocol& protocol, std::int64_t& stamp,
           double& left_m, double& right_m, double left_mps, double right_mps, int frames) {
  for (int i = 0; i < frames; ++i) {
    stamp += kFramePeriodNs;
    left_m += left_mps * 0.02;
    right_m += right_mps * 0.02;
    const auto to_mm = [](double m) { return static_cast<std::int32_t>(std::llround(m * 1000.0)); };
    const CanFrame frame = agilex::EncodeWheelOdometers({to_mm(left_m), to_mm(right_m)}, stamp);
    integrator.AddEvent(protocol.Decode(frame));
  }
}

TEST(WheelOdometryTest, StraightLine) {
  WheelOdometryIntegrator integrator;
  AgilexV2Protocol protocol;
  std::int64_t stamp = 0;
  double left = 0.0, right = 0.0;
  Drive(integrator, protocol, stamp, left, right, 0.3, 0.3, 1);    // baseline
  Drive(integrator, protocol, stamp, left, right, 0.3, 0.3, 500);  // 10 s at 0.3 m/s
  const OdometrySample& sample = integrator.latest();
  EXPECT_NEAR(sample.pose.x_m, 3.0, 1e-3);
  EXPECT_NEAR(sample.pose.y_m, 0.0, 1e-9);
  EXPECT_NEAR(sample.pose.yaw_rad, 0.0, 1e-9);
  EXPECT_NEAR(sample.linear_velocity_mps, 0.3, 0.051);
  EXPECT_EQ(sample.stamp_ns, stamp);
  EXPECT_EQ(integrator.stats().integrated_frames, 500U);
  EXPECT_EQ(integrator.stats().rejected_jumps, 0U);
}

TEST(WheelOdometryTest, PureRotationUsesTheEffectiveTrackWidth) {
  WheelOdometryOptions options;
  options.effective_track_width_m = 0.6;
  WheelOdometryIntegrator integrator(options);
  AgilexV2Protocol protocol;
  std::int64_t stamp = 0;
  double left = 0.0, right = 0.0;
  Drive(integrator, protocol, stamp, left, right, 0, 0, 1);
  // Wheels at ∓v for 4 s with v = b·(π/2)/(2·4 s), so Δθ = 2·v·4 s/b = π/2 in place.
  const double wheel_mps = 0.6 * (kPi / 2) / 2.0 / 4.0;
  Drive(integrator, protocol, stamp, left, right, -wheel_mps, wheel_mps, 200);
  EXPECT_NEAR(integrator.latest().pose.x_m, 0.0, 1e-9);
  EXPECT_NEAR(integrator.latest().pose.y_m, 0.0, 1e-9);
  EXPECT_NEAR(integrator.latest().pose.yaw_rad, kPi / 2, 2e-3);  // mm rounding of the counters
}

TEST(WheelOdometryTest, ConstantCurvatureArcIsExact) {
  // Quarter circle of radius 1 m with b = 0.5: left wheel on r = 0.75, right on r = 1.25.
  const Pose2D end = IntegrateDifferentialDrive({}, 0.75 * kPi / 2, 1.25 * kPi / 2, 0.5);
  EXPECT_NEAR(end.x_m, 1.0, 1e-12);
  EXPECT_NEAR(end.y_m, 1.0, 1e-12);
  EXPECT_NEAR(end.yaw_rad, kPi / 2, 1e-12);
}

TEST(WheelOdometryTest, CounterWrapAroundIsOneStep) {
  WheelOdometryIntegrator integrator;
  constexpr std::int32_t kMax = std::numeric_limits<std::int32_t>::max();
  constexpr std::int32_t kMin = std::numeric_limits<std::int32_t>::min();
  ASSERT_TRUE(integrator.AddOdometers(0, kMax - 2, kMin + 3));
  // Left: +6 mm across the positive wrap; right: −6 mm across the negative wrap.
  ASSERT_TRUE(integrator.AddOdometers(kFramePeriodNs, kMin + 3, kMax - 2));
  const WheelOdometryOptions defaults;
  EXPECT_NEAR(integrator.latest().pose.yaw_rad, -0.012 / defaults.effective_track_width_m, 1e-12);
  EXPECT_NEAR(integrator.latest().pose.x_m, 0.0, 1e-6);
  EXPECT_EQ(integrator.stats().rejected_jumps, 0U);
}

TEST(WheelOdometryTest, ImplausibleJumpIsRejectedAndCounted) {
  WheelOdometryIntegrator integrator;
  ASSERT_TRUE(integrator.AddOdometers(0, 0, 0));
  ASSERT_TRUE(integrator.AddOdometers(kFramePeriodNs, 6, 6));
  EXPECT_FALSE(integrator.AddOdometers(2 * kFramePeriodNs, 900'000, 6));  // a corrupt frame
  ASSERT_TRUE(integrator.AddOdometers(3 * kFramePeriodNs, 18, 18));       // continues from 6
  EXPECT_NEAR(integrator.latest().pose.x_m, 0.018, 1e-12);
  EXPECT_EQ(integrator.stats().rejected_jumps, 1U);
  EXPECT_EQ(integrator.stats().rebaselines, 0U);
}

TEST(WheelOdometryTest, LostFramesAreNotJumps) {
  WheelOdometryIntegrator integrator;
  ASSERT_TRUE(integrator.AddOdometers(0, 0, 0));
  // One second without frames at 1 m/s: 1 m is plausible over that interval.
  ASSERT_TRUE(integrator.AddOdometers(1'000'000'000, 1000, 1000));
  EXPECT_NEAR(integrator.latest().pose.x_m, 1.0, 1e-12);
  EXPECT_EQ(integrator.stats().rejected_jumps, 0U);
}

TEST(WheelOdometryTest, CounterResetRebaselinesWithoutMoving) {
  WheelOdometryIntegrator integrator;
  ASSERT_TRUE(integrator.AddOdometers(0, 50'000, 50'000));
  ASSERT_TRUE(integrator.AddOdometers(kFramePeriodNs, 50'010, 50'010));
  // The base restarts: counters near zero from now on.
  EXPECT_FALSE(integrator.AddOdometers(2 * kFramePeriodNs, 0, 0));
  EXPECT_FALSE(integrator.AddOdometers(3 * kFramePeriodNs, 5, 5));
  EXPECT_TRUE(integrator.AddOdometers(4 * kFramePeriodNs, 10, 10));  // third agreeing: rebase
  ASSERT_TRUE(integrator.AddOdometers(5 * kFramePeriodNs, 20, 20));
  EXPECT_NEAR(integrator.latest().pose.x_m, 0.010 + 0.010, 1e-12);
  EXPECT_EQ(integrator.stats().rebaselines, 1U);
  EXPECT_EQ(integrator.stats().rejected_jumps, 3U);
}

TEST(WheelOdometryTest, OlderFrameIsIgnored) {
  WheelOdometryIntegrator integrator;
  ASSERT_TRUE(integrator.AddOdometers(100, 0, 0));
  EXPECT_FALSE(integrator.AddOdometers(50, 10, 10));
  EXPECT_EQ(integrator.stats().stamp_regressions, 1U);
  EXPECT_EQ(integrator.latest().pose.x_m, 0.0);
}

TEST(WheelOdometryTest, VelocityCrossCheckFlagsSlipAndStaleOdometers) {
  WheelOdometryIntegrator integrator;
  ASSERT_TRUE(integrator.AddOdometers(0, 0, 0));
  // Base says 0.3 m/s, odometers agree: no mismatch.
  integrator.AddVelocity(kFramePeriodNs, 0.3, 0.0);
  ASSERT_TRUE(integrator.AddOdometers(kFramePeriodNs, 6, 6));
  EXPECT_EQ(integrator.stats().linear_velocity_mismatches, 0U);
  // Base says 1 m/s, odometers still 0.3 m/s: mismatch (slip or a wrong scale).
  integrator.AddVelocity(2 * kFramePeriodNs, 1.0, 0.0);
  ASSERT_TRUE(integrator.AddOdometers(2 * kFramePeriodNs, 12, 12));
  EXPECT_EQ(integrator.stats().linear_velocity_mismatches, 1U);
  // Odometers frozen while the base keeps reporting motion: one stale episode.
  for (int i = 3; i < 30; ++i) {
    integrator.AddVelocity(i * kFramePeriodNs, 0.3, 0.0);
    static_cast<void>(integrator.AddOdometers(i * kFramePeriodNs, 12, 12));
  }
  EXPECT_EQ(integrator.stats().stale_odometer_episodes, 1U);
}

TEST(AgilexProtocolTest, CountsEveryKindOfFrame) {
  AgilexV2Protocol protocol;
  agilex::SystemState state;
  state.rolling_counter = 254;
  EXPECT_EQ(protocol.Decode(agilex::EncodeSystemState(state, 0)).kind,
            OdometryEvent::Kind::kIgnored);
  state.rolling_counter = 255;
  static_cast<void>(protocol.Decode(agilex::EncodeSystemState(state, 0)));
  state.rolling_counter = 1;  // 0 was lost
  static_cast<void>(protocol.Decode(agilex::EncodeSystemState(state, 0)));
  EXPECT_EQ(protocol.stats().rolling_counter_skips, 1U);
  EXPECT_EQ(protocol.system_state().rolling_counter, 1);

  const auto velocity = protocol.Decode(agilex::EncodeMotionState({300, -100, 0}, 7));
  EXPECT_EQ(velocity.kind, OdometryEvent::Kind::kBodyVelocity);
  EXPECT_DOUBLE_EQ(velocity.linear_velocity_mps, 0.3);
  EXPECT_DOUBLE_EQ(velocity.angular_velocity_radps, -0.1);
  EXPECT_EQ(velocity.stamp_ns, 7);

  EXPECT_EQ(protocol.Decode(agilex::EncodeMotorFeedback({1, 100, 2, 3}, 0)).kind,
            OdometryEvent::Kind::kIgnored);
  EXPECT_EQ(protocol.motor_feedback()[1].speed_rpm, 100);

  CanFrame unknown;
  unknown.id = 0x123;
  unknown.dlc = 8;
  EXPECT_EQ(protocol.Decode(unknown).kind, OdometryEvent::Kind::kUnknownId);
  CanFrame short_frame = agilex::EncodeWheelOdometers({1, 1}, 0);
  short_frame.dlc = 4;
  EXPECT_EQ(protocol.Decode(short_frame).kind, OdometryEvent::Kind::kMalformed);
  EXPECT_EQ(protocol.stats().unknown_frames, 1U);
  EXPECT_EQ(protocol.stats().malformed_frames, 1U);
  EXPECT_EQ(protocol.stats().frames, 7U);
  EXPECT_EQ(protocol.used_ids().size(), 7U);
}

}  // namespace
}  // namespace doa::can_odom
