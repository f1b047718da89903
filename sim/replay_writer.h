// Writes a replay folder (docs/replay-format.md) from a simulator run: the M10P byte stream and
// its timing index, the CAN traffic as a candump log, ground truth (TUM), per-revolution labels,
// a CARMEN export and meta.txt. Files are written under temporary names and renamed when the
// run is complete, meta.txt last, so a folder with meta.txt is always whole.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "common/result.h"
#include "sim/simulator.h"

namespace doa::sim {

struct ReplaySummary {
  std::uint64_t scans = 0;
  std::uint64_t degenerate_scans = 0;
  std::uint64_t lidar_packets = 0;
  std::uint64_t lidar_bytes = 0;
  std::uint64_t can_frames = 0;
  std::uint64_t ground_truth_samples = 0;
  double duration_s = 0.0;
  double route_length_m = 0.0;
};

// Called after every scan with (scans so far, simulated seconds so far).
using ReplayProgress = std::function<void(std::uint64_t scans, double sim_s)>;

// Runs `sim` to its end (it must be fresh) and writes the folder `dir` (created if needed).
Result<ReplaySummary> WriteReplayFolder(Simulator& sim, const std::string& dir,
                                        const ReplayProgress& progress = {});

// CARMEN export resolution: the M10P's beams (≈ 0.216° apart, not quite uniform) are resampled
// to this uniform grid by nearest beam, since ROBOTLASER1 lines need one angular step.
inline constexpr int kCarmenBeams = 1440;  // 0.25°

// One `ROBOTLASER1` line (no newline) for a scan with its odometry pose; exposed for tests.
std::string FormatCarmenLaserLine(const LaserScan& scan, const Pose2D& odometry_pose,
                                  const Pose2D& laser_mount);

}  // namespace doa::sim
