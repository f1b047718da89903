#include "daemon/inputs.h"

#include <fmt/format.h>

#include <charconv>
#include <fstream>
#include <sstream>

#include "common/monotonic_clock.h"
#include "daemon/replay_meta.h"
#include "drivers/can_odom/agilex_protocol.h"
#include "drivers/can_odom/candump_frame_source.h"
#include "drivers/can_odom/socketcan_frame_source.h"
#include "drivers/m10p/fd_byte_source.h"
#include "drivers/m10p/replay_byte_source.h"
#include "drivers/m10p/serial_byte_source.h"
#include "mcap/mcap_replay_sources.h"
#include "mcap/robot_log.h"

namespace doa::daemon {
namespace {

// Both replay sources start together a little after opening, on one origin, so that lidar and
// CAN stay in step (common/replay_pacing.h).
constexpr std::int64_t kReplayStartDelayNs = 50'000'000;

Result<Inputs> OpenReplay(const ReplayOptions& replay) {
  io::ReplayClock clock;
  clock.pacing = replay.as_fast_as_possible ? io::Pacing::kAsFastAsPossible : io::Pacing::kRealTime;
  clock.stamps = io::StampMode::kRecorded;
  clock.speed = replay.speed;
  clock.start_mono_ns = MonotonicNowNs() + kReplayStartDelayNs;
  if (mcap::IsMcapPath(replay.folder)) {  // a recording: the same drivers read its messages
    auto recording = mcap::OpenMcapReplay(replay.folder, clock);
    if (!recording.ok()) return recording.error();
    return Inputs{std::move(recording->lidar), std::move(recording->odometry)};
  }
  auto lidar = m10p::ReplayByteSource::OpenFolder(replay.folder, clock);
  if (!lidar.ok()) return lidar.error();
  // The lidar source maps its first packet's stamp to the start; the CAN log must use the same
  // origin, not its own first frame.
  clock.origin_stamp_ns = (*lidar)->first_stamp_ns();
  auto odometry = can_odom::CandumpFrameSource::Open(replay.folder + "/odom.candump", clock);
  if (!odometry.ok()) return odometry.error();
  return Inputs{std::move(*lidar), std::move(*odometry)};
}

}  // namespace

m10p::ScanAssemblerOptions AssemblerOptions(const LidarConfig& lidar) {
  m10p::ScanAssemblerOptions options;
  options.geometry.clockwise = lidar.clockwise;
  options.geometry.angle_offset_deg = lidar.angle_offset_deg;
  options.geometry.min_range_m = lidar.min_range_m;
  options.geometry.max_range_m = lidar.max_range_m;
  options.geometry.high_reflection_mode = lidar.high_reflection_mode;
  options.geometry.apply_device_angle_correction = lidar.apply_device_angle_correction;
  options.min_beams_per_scan = static_cast<std::uint32_t>(lidar.min_beams_per_scan);
  return options;
}

can_odom::WheelOdometryOptions IntegratorOptions(const OdometryConfig& odometry) {
  can_odom::WheelOdometryOptions options;
  options.effective_track_width_m = odometry.effective_track_width_m;
  options.left_scale = odometry.left_scale;
  options.right_scale = odometry.right_scale;
  options.max_wheel_speed_mps = odometry.max_wheel_speed_mps;
  return options;
}

Result<Inputs> OpenInputs(const DaemonConfig& config, const ReplayOptions& replay) {
  if (!replay.folder.empty()) return OpenReplay(replay);
  Inputs inputs;
  const LidarConfig& lidar = config.lidar;
  if (lidar.source == "serial") {
    m10p::SerialPortOptions options;
    options.port_name = lidar.device;
    options.baud = static_cast<int>(lidar.baud);
    options.wait_for_port = true;
    auto source = m10p::SerialByteSource::Open(options);
    if (!source.ok()) return source.error();
    inputs.lidar = std::move(*source);
  } else {
    auto source = m10p::FdByteSource::Open(lidar.device);
    if (!source.ok()) return source.error();
    inputs.lidar = std::move(*source);
  }
  const OdometryConfig& odometry = config.odometry;
  if (odometry.source == "socketcan") {
    can_odom::SocketCanOptions options;
    options.interface_name = odometry.interface;
    const can_odom::AgilexV2Protocol protocol;
    options.standard_ids.assign(protocol.used_ids().begin(), protocol.used_ids().end());
    // Unattended: an adapter missing at start-up is waited for, like one unplugged later.
    options.wait_for_interface = true;
    auto source = can_odom::SocketCanFrameSource::Open(options);
    if (!source.ok()) return source.error();
    inputs.odometry = std::move(*source);
  } else {
    io::ReplayClock clock;
    clock.pacing = odometry.candump_pace == "real-time" ? io::Pacing::kRealTime
                                                        : io::Pacing::kAsFastAsPossible;
    // A live lidar is stamped on receipt: the log's frames must be on the same clock.
    clock.stamps = io::StampMode::kReceive;
    clock.start_mono_ns = odometry.candump_start_mono_ns;
    if (odometry.candump_origin_ns >= 0) clock.origin_stamp_ns = odometry.candump_origin_ns;
    auto source = can_odom::CandumpFrameSource::Open(odometry.candump_path, clock);
    if (!source.ok()) return source.error();
    inputs.odometry = std::move(*source);
  }
  return inputs;
}

Status ApplyReplayMeta(const std::string& folder, bool update_thresholds, DaemonConfig& config) {
  if (mcap::IsMcapPath(folder)) {
    // A recording's "doa.replay_meta" record holds meta.txt's keys: checked by the same reader.
    auto values = mcap::ReadReplayMeta(folder);
    if (!values.ok()) return values.error();
    std::string text;
    for (const auto& [key, value] : *values) {
      if (key == "recorded_by") continue;  // the recording's provenance, not a meta.txt key
      text += key + "=" + value + "\n";
    }
    return ApplyReplayMetaText(text, folder, update_thresholds, config);
  }
  const std::string path = folder + "/meta.txt";
  std::ifstream file(path);
  if (!file) return Error{fmt::format("{}: cannot open (is {} a replay folder?)", path, folder)};
  std::stringstream text;
  text << file.rdbuf();
  return ApplyReplayMetaText(text.str(), path, update_thresholds, config);
}

}  // namespace doa::daemon
