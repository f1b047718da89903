// Writing a scan into a particle's map as GMapping's registerScan does: every cell a beam
// crosses gets a visit, the endpoint cell gets a hit (and the hit point for its mean) when the
// beam returned within the usable range; beams clipped at the usable range, and no-return beams
// when configured, only clear free space.
#pragma once

#include <array>
#include <cstdint>

#include "common/laser_scan.h"
#include "common/pose2d.h"
#include "slam/occupancy_grid.h"
#include "slam/scan_matcher.h"

namespace doa::slam {

struct RegistrationBeams {
  std::uint32_t count = 0;
  std::array<double, LaserScan::kMaxBeams> end_x{};  // laser frame, at min(range, max_urange)
  std::array<double, LaserScan::kMaxBeams> end_y{};
  std::array<bool, LaserScan::kMaxBeams> hit{};
  double reach_m = 0.0;  // longest beam, for growing the map window
};

void PrepareRegistrationBeams(const LaserScan& scan, const RangeLimits& limits,
                              bool no_return_clears, int step, RegistrationBeams& out);

// Grows the map window to hold the scan, then traces every beam from the laser pose.
void RegisterScan(OccupancyGrid& map, const RegistrationBeams& beams, const Pose2D& laser_pose);

}  // namespace doa::slam
