// libFuzzer target: arbitrary text as a replay folder's meta.txt. It is validated like the
// configuration: whatever it accepts leaves finite values in their ranges (issue 23 item 4:
// track width 0, NaN and inf used to be accepted and divided by).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "daemon/replay_meta.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  doa::daemon::DaemonConfig config;
  const doa::Status status =
      doa::daemon::ApplyReplayMetaText(text, "meta.txt", size % 2 == 0, config);
  if (!status.ok()) {
    if (status.error().message.rfind("meta.txt", 0) != 0) std::abort();
    return 0;
  }
  const double w = config.odometry.effective_track_width_m;
  if (!std::isfinite(w) || w < 0.05 || w > 10.0) std::abort();
  if (!(config.lidar.max_range_m > config.lidar.min_range_m)) std::abort();
  for (double v : {config.lidar.angle_offset_deg, config.filter.laser_mount.x_m,
                   config.filter.laser_mount.y_m, config.filter.laser_mount.yaw_rad,
                   config.filter.linear_update_m, config.filter.angular_update_rad}) {
    if (!std::isfinite(v)) std::abort();
  }
  return 0;
}
