#include "daemon/record/record_setup.h"

#include <fmt/format.h>

namespace doa::daemon {

RecorderOptions RecorderOptionsFor(const DaemonConfig& config, bool lossless) {
  RecorderOptions options;
  options.config = config.record;
  options.directory = config.record.directory.empty() ? config.output.state_dir + "/recordings"
                                                      : config.record.directory;
  options.can_interface = config.odometry.interface;
  options.lossless = lossless;
  const auto number = [](double value) { return fmt::format("{}", value); };
  mcap::StringMap& meta = options.replay_meta;
  meta["format_version"] = "1";
  meta["m10p_clockwise"] = config.lidar.clockwise ? "true" : "false";
  meta["m10p_angle_offset_deg"] = number(config.lidar.angle_offset_deg);
  meta["m10p_min_range_m"] = number(static_cast<double>(config.lidar.min_range_m));
  meta["m10p_max_range_m"] = number(static_cast<double>(config.lidar.max_range_m));
  meta["lidar_mount_x_m"] = number(config.filter.laser_mount.x_m);
  meta["lidar_mount_y_m"] = number(config.filter.laser_mount.y_m);
  meta["lidar_mount_yaw_rad"] = number(config.filter.laser_mount.yaw_rad);
  meta["odometry_track_width_m"] = number(config.odometry.effective_track_width_m);
  meta["linear_update_m"] = number(config.filter.linear_update_m);
  meta["angular_update_rad"] = number(config.filter.angular_update_rad);
  meta["can_interface"] = config.odometry.interface;
  return options;
}

}  // namespace doa::daemon
