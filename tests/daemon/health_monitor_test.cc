#include "daemon/health_monitor.h"

#include <gtest/gtest.h>

namespace doa::daemon {
namespace {

constexpr std::int64_t kSecond = 1'000'000'000;

struct Fixture {
  Health health;
  SystemdNotifier notifier{"", 0};  // no systemd: the messages go nowhere
  bool lidar_ended = false;
  bool odometry_ended = false;

  HealthMonitor Make(bool lossless) {
    HealthMonitorOptions options;
    options.lidar_silence_timeout_s = 1.0;
    options.odometry_silence_timeout_s = 2.0;
    options.lossless = lossless;
    const auto probe = [](const bool& ended, const char* name) {
      return InputProbe{[name] { return std::string(name); }, [] { return std::string(); },
                        [&ended] { return ended; }};
    };
    return HealthMonitor(options, health, notifier, probe(lidar_ended, "lidar"),
                         probe(odometry_ended, "odometry"), 0);
  }
};

TEST(HealthMonitorTest, ASilentInputDegradesTheStateAndTheQuality) {
  Fixture f;
  HealthMonitor monitor = f.Make(false);
  monitor.Track(kSecond / 2, false, true);
  EXPECT_EQ(monitor.InputQuality(), PoseQuality::kTracking);
  EXPECT_EQ(monitor.OverallState(false, false), "starting");
  EXPECT_EQ(monitor.OverallState(false, true), "running");
  // No scan for more than 1 s: odometry-only; the odometry has 2 s.
  monitor.Track(3 * kSecond / 2, false, true);
  EXPECT_EQ(monitor.InputQuality(), PoseQuality::kOdometryOnly);
  EXPECT_EQ(monitor.OverallState(false, true), "degraded");
  EXPECT_EQ(monitor.OverallState(true, true), "stopping");
  EXPECT_NE(monitor.StatusLine(3 * kSecond / 2, "degraded").find("degraded"), std::string::npos);
}

TEST(HealthMonitorTest, ALosslessReplayAlwaysTracks) {
  Fixture f;
  HealthMonitor monitor = f.Make(true);
  monitor.Track(10 * kSecond, false, true);
  EXPECT_EQ(monitor.InputQuality(), PoseQuality::kTracking);
}

TEST(HealthMonitorTest, TheWatchdogIsWithheldWhileARunningThreadMakesNoProgress) {
  Fixture f;
  HealthMonitor monitor = f.Make(false);
  monitor.WatchdogTick(false);  // no heartbeat has moved since the start
  EXPECT_TRUE(monitor.watchdog_withheld());
  f.health.lidar.heartbeat.Add();
  f.health.odometry.heartbeat.Add();
  f.health.slam.heartbeat.Add();
  monitor.WatchdogTick(false);
  EXPECT_FALSE(monitor.watchdog_withheld());
  f.health.odometry.heartbeat.Add();  // the lidar and the SLAM thread stall
  monitor.WatchdogTick(false);
  EXPECT_TRUE(monitor.watchdog_withheld());
  // A reader whose stream ended and a finished SLAM thread are done, not stuck.
  f.lidar_ended = true;
  f.health.odometry.heartbeat.Add();
  monitor.WatchdogTick(true);
  EXPECT_FALSE(monitor.watchdog_withheld());
}

}  // namespace
}  // namespace doa::daemon
