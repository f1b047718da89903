// Issue 23 item 4: a replay's meta.txt goes through the configuration's checks. Before, track
// width 0, NaN and inf were accepted (and divided by) and unknown keys ignored.
#include <gtest/gtest.h>

#include <fstream>

#include "daemon/inputs.h"
#include "temp_dir.h"

namespace doa::daemon {
namespace {

constexpr const char* kGoodMeta =
    "# doa-sim replay folder\nformat_version=1\nscenario=eval-office\nseed=42\n"
    "duration_s=20.000000000\ntime_origin_ns=1700000000000000000\nm10p_clockwise=false\n"
    "m10p_angle_offset_deg=1.5\nm10p_min_range_m=0.15\nm10p_max_range_m=25\n"
    "lidar_mount_x_m=0.1\nlidar_mount_y_m=0\nlidar_mount_yaw_rad=0\n"
    "odometry_track_width_m=0.62\nlinear_update_m=0.05\nangular_update_rad=0.05\n"
    "description=a furnished office\n";

std::string Apply(const std::string& meta, DaemonConfig& config, bool thresholds = true) {
  testing::TempDir dir;
  std::ofstream(dir.File("meta.txt")) << meta;
  const Status status = ApplyReplayMeta(dir.path(), thresholds, config);
  if (status.ok()) return "ok";
  const std::string message = status.error().message;
  return message.substr(message.find("meta.txt"));
}

TEST(ReplayMeta, AppliesTheSensorSetUp) {
  DaemonConfig config;
  ASSERT_EQ(Apply(kGoodMeta, config), "ok");
  EXPECT_FALSE(config.lidar.clockwise);
  EXPECT_DOUBLE_EQ(config.lidar.angle_offset_deg, 1.5);
  EXPECT_DOUBLE_EQ(config.filter.laser_mount.x_m, 0.1);
  EXPECT_DOUBLE_EQ(config.odometry.effective_track_width_m, 0.62);
  EXPECT_DOUBLE_EQ(config.filter.linear_update_m, 0.05);
  DaemonConfig kept;
  ASSERT_EQ(Apply(kGoodMeta, kept, false), "ok");
  EXPECT_DOUBLE_EQ(kept.filter.linear_update_m, DaemonConfig{}.filter.linear_update_m);
}

TEST(ReplayMeta, RejectsWhatTheConfigurationRejects) {
  const auto error = [](const std::string& line) {
    DaemonConfig config;
    return Apply(std::string(kGoodMeta) + line + "\n", config);
  };
  EXPECT_EQ(error("odometry_track_width_m=0"), "meta.txt:18: odometry_track_width_m given twice");
  const auto only = [](const std::string& meta) {
    DaemonConfig config;
    return Apply(meta, config);
  };
  EXPECT_EQ(only("odometry_track_width_m=0\n"),
            "meta.txt:1: odometry_track_width_m (odometry.effective_track_width_m) = 0 is out of "
            "range [0.05, 10]");
  EXPECT_EQ(only("scenario=x\nodometry_track_width_m=nan\n"),
            "meta.txt:2: odometry_track_width_m=nan is not a finite number");
  EXPECT_EQ(only("lidar_mount_x_m=inf\n"),
            "meta.txt:1: lidar_mount_x_m=inf is not a finite number");
  EXPECT_EQ(only("lidar_mount_x_m=1e400\n"),
            "meta.txt:1: lidar_mount_x_m=1e400 is not a finite number");
  EXPECT_EQ(only("m10p_min_range_m=30\nm10p_max_range_m=20\n"),
            "meta.txt:2: m10p_max_range_m (lidar.max_range_m): must be larger than min_range_m");
  EXPECT_EQ(only("odometry_trackwidth_m=0.5\n"),
            "meta.txt:1: unknown key odometry_trackwidth_m (docs/replay-format.md lists the keys)");
  EXPECT_EQ(only("m10p_clockwise=yes\n"),
            "meta.txt:1: m10p_clockwise must be true or false, not \"yes\"");
  EXPECT_EQ(only("seed=forty-two\n"), "meta.txt:1: seed=forty-two is not an integer");
  EXPECT_EQ(only("just a line\n"), "meta.txt:1: expected key=value");
  EXPECT_EQ(
      only("linear_update_m=-1\n").rfind("meta.txt:1: linear_update_m (slam.linear_update_m)", 0),
      0U)
      << only("linear_update_m=-1\n");
}

}  // namespace
}  // namespace doa::daemon
