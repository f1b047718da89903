#include "daemon/health.h"

#include <gtest/gtest.h>

#include "daemon/control_protocol.h"

namespace doa::daemon {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(HealthTracker, WaitingThenOkThenSilentThenRecovered) {
  Health health;
  HealthTracker tracker(0.5, 0.2, 1000 * kMs);
  EXPECT_FALSE(tracker.Update(health, 1100 * kMs).lidar_changed);
  EXPECT_EQ(tracker.lidar_state(), InputState::kWaiting);

  health.lidar.last_scan_wall_ns.Set(1200 * kMs);
  health.odometry.last_sample_wall_ns.Set(1200 * kMs);
  HealthTracker::Transition t = tracker.Update(health, 1250 * kMs);
  EXPECT_TRUE(t.lidar_changed);
  EXPECT_TRUE(t.odometry_changed);
  EXPECT_EQ(tracker.lidar_state(), InputState::kOk);

  // Odometry goes silent after 0.2 s, the lidar after 0.5 s.
  t = tracker.Update(health, 1450 * kMs);
  EXPECT_TRUE(t.odometry_changed);
  EXPECT_EQ(tracker.odometry_state(), InputState::kSilent);
  EXPECT_EQ(tracker.lidar_state(), InputState::kOk);
  tracker.Update(health, 1800 * kMs);
  EXPECT_EQ(tracker.lidar_state(), InputState::kSilent);

  health.odometry.last_sample_wall_ns.Set(1900 * kMs);
  t = tracker.Update(health, 1910 * kMs);
  EXPECT_TRUE(t.odometry_changed);
  EXPECT_EQ(tracker.odometry_state(), InputState::kOk);
}

TEST(HealthTracker, NeverHeardFromBecomesSilent) {
  Health health;
  HealthTracker tracker(0.5, 0.2, 0);
  tracker.Update(health, 600 * kMs);
  EXPECT_EQ(tracker.lidar_state(), InputState::kSilent);
  EXPECT_EQ(tracker.odometry_state(), InputState::kSilent);
}

TEST(HealthTracker, RatesOverOneSecondAndStatusLineParses) {
  Health health;
  HealthTracker tracker(0.5, 0.2, 0);
  health.lidar.scans.Add(12);
  health.odometry.samples.Add(50);
  health.slam.updates.Add(3);
  health.lidar.last_scan_wall_ns.Set(990 * kMs);
  health.slam.factor.Set(0.25);
  health.slam.neff.Set(27.5);
  tracker.Update(health, 1000 * kMs);
  EXPECT_DOUBLE_EQ(tracker.lidar_scan_rate_hz(), 12.0);
  EXPECT_DOUBLE_EQ(tracker.odometry_rate_hz(), 50.0);
  EXPECT_DOUBLE_EQ(tracker.update_rate_hz(), 3.0);

  const std::string line = tracker.StatusLine(health, 1000 * kMs, "running");
  Result<ReplyLine> parsed = ParseReplyLine(line);
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_EQ(parsed->word, "status");
  EXPECT_EQ(parsed->fields.at("state"), "running");
  EXPECT_EQ(parsed->fields.at("lidar"), "ok");
  EXPECT_EQ(parsed->fields.at("lidar_hz"), "12.00");
  EXPECT_EQ(parsed->fields.at("lidar_age_ms"), "10.0");
  EXPECT_EQ(parsed->fields.at("odometry_age_ms"), "-1.0");
  EXPECT_EQ(parsed->fields.at("factor"), "0.2500");
  EXPECT_EQ(parsed->fields.at("neff"), "27.500");
}

}  // namespace
}  // namespace doa::daemon
