// Opening the daemon's two inputs from the configuration, or from a replay folder: the lidar
// ByteSource (libserialport, fd/pty, m10p.bin replay) and the CanFrameSource (SocketCAN,
// candump log), with the options of the decoder and the odometry integrator they feed.
#pragma once

#include <memory>
#include <string>

#include "common/result.h"
#include "daemon/config.h"
#include "drivers/can_odom/can_frame_source.h"
#include "drivers/can_odom/wheel_odometry.h"
#include "drivers/m10p/byte_source.h"
#include "drivers/m10p/scan_assembler.h"

namespace doa::daemon {

struct ReplayOptions {
  std::string folder;  // docs/replay-format.md; empty = live inputs from the configuration
  bool as_fast_as_possible = false;
  double speed = 1.0;
};

struct Inputs {
  std::unique_ptr<m10p::ByteSource> lidar;
  std::unique_ptr<can_odom::CanFrameSource> odometry;
};

Result<Inputs> OpenInputs(const DaemonConfig& config, const ReplayOptions& replay);

m10p::ScanAssemblerOptions AssemblerOptions(const LidarConfig& lidar);
can_odom::WheelOdometryOptions IntegratorOptions(const OdometryConfig& odometry);

// A replay folder's meta.txt overrides the lidar geometry, the lidar mounting and the track
// width the simulator used; with `update_thresholds` also the filter's update thresholds the
// scenario is evaluated with (linear_update_m, angular_update_rad). Absent keys keep the
// configuration's values.
Status ApplyReplayMeta(const std::string& folder, bool update_thresholds, DaemonConfig& config);

}  // namespace doa::daemon
