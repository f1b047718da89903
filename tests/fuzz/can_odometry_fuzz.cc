// libFuzzer target: arbitrary CAN traffic (11-byte records: id selector, stamp step, dlc, 8
// data bytes) through the AgileX decoder and the wheel-odometry integrator. The pose must stay
// finite and the counters consistent whatever the bus carries.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "drivers/can_odom/agilex_protocol.h"
#include "drivers/can_odom/wheel_odometry.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::uint32_t kIds[] = {0x311, 0x221, 0x211, 0x251, 0x252, 0x253, 0x254, 0x123};
  doa::can_odom::AgilexV2Protocol protocol;
  doa::can_odom::WheelOdometryIntegrator integrator;
  std::int64_t stamp_ns = 0;
  std::uint64_t frames = 0;
  for (std::size_t pos = 0; pos + 11 <= size; pos += 11) {
    doa::can_odom::CanFrame frame;
    frame.id = kIds[data[pos] & 7];
    frame.extended_id = (data[pos] & 0x80) != 0;
    // Mostly forward in time; 0xFF steps backwards to exercise stamp regressions.
    stamp_ns += data[pos + 1] == 0xFF ? -5'000'000 : std::int64_t{data[pos + 1]} * 1'000'000;
    frame.stamp_ns = stamp_ns;
    frame.dlc = static_cast<std::uint8_t>(data[pos + 2] % 9);
    for (std::size_t i = 0; i < 8; ++i) frame.data[i] = data[pos + 3 + i];
    integrator.AddEvent(protocol.Decode(frame));
    ++frames;
  }
  const auto& pose = integrator.latest().pose;
  if (!std::isfinite(pose.x_m) || !std::isfinite(pose.y_m) || !std::isfinite(pose.yaw_rad)) {
    std::abort();
  }
  const auto& stats = protocol.stats();
  if (stats.frames != frames) std::abort();
  if (stats.odometry_frames + stats.motion_frames + stats.system_frames + stats.motor_frames +
          stats.unknown_frames + stats.malformed_frames !=
      frames) {
    std::abort();
  }
  if (integrator.stats().odometer_frames != stats.odometry_frames) std::abort();
  return 0;
}
