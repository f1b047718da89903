// A tiny replay folder (docs/replay-format.md) written with the drivers' own encoders: a robot
// driving a gentle arc through a furnished 10 m x 6 m room, seen by an M10P (byte-exact packets
// + m10p.index) and reporting AgileX 0x311/0x221 odometry (candump log), noise-free so that
// results are easy to reason about. Seconds of data, a few hundred kB: for daemon tests.
#pragma once

#include <cstdint>
#include <string>

#include "common/pose2d.h"
#include "common/result.h"

namespace doa::daemon::testing {

struct TinyReplayOptions {
  double duration_s = 4.0;
  // Only the drive from start_s on (the same packets and frames as a folder from 0 has, so
  // a folder cut in two at start_s continues the other exactly; the odometer keeps counting).
  double start_s = 0.0;
  double linear_velocity_mps = 0.3;
  double angular_velocity_radps = 0.1;
  // CAN silence: no frames with stamps in [gap_start_s, gap_end_s) after the start (0 = none).
  double can_gap_start_s = 0.0;
  double can_gap_end_s = 0.0;
  // Odometer faults: one corrupt 0x311 frame (±100 m) at this time; the counters restarting
  // from zero (a base controller reboot) at this time (0 = none).
  double odometer_glitch_at_s = 0.0;
  double odometer_reset_at_s = 0.0;
  // Extra 0x221 frames at bus speed (one per 250 us) from can_burst_at_s on.
  std::int64_t can_burst_frames = 0;
  double can_burst_at_s = 0.0;
};

inline constexpr std::int64_t kTinyReplayStartNs = 1'700'000'000'000'000'000;

struct TinyReplay {
  std::uint64_t packets = 0;
  std::uint64_t revolutions = 0;
  std::uint64_t can_frames = 0;
  std::int64_t first_packet_stamp_ns = 0;  // m10p.index's first stamp
  std::int64_t first_can_stamp_ns = 0;     // odom.candump's first stamp (earlier)
};

// The robot's true pose (world frame) at a stamp of the replay's clock.
Pose2D TinyReplayTruePose(const TinyReplayOptions& options, std::int64_t stamp_ns);

Result<TinyReplay> WriteTinyReplay(const std::string& dir, const TinyReplayOptions& options = {});

}  // namespace doa::daemon::testing
