// Writing a scan into a particle's map as GMapping's registerScan does: every cell a beam
// crosses gets a visit, the endpoint cell gets a hit (and the hit point for its mean) when the
// beam returned within the usable range; beams clipped at the usable range, and no-return beams
// when configured, only clear free space.
//
// Thinned rays (BeamSelectionConfig::thin_rays): near the sensor the M10P's 1667 rays cross every
// cell many times (13 per 5 cm cell at 1 m), far away less than once. With thinning, ray i is
// traced only from ρ(i) = δ / (2^(k+1)·Δφ) outwards, k = the number of trailing zero bits of i
// (Δφ the scan's angular step, δ the cell size): at any distance the traced rays are then
// between δ/2 and δ apart, so every cell is still crossed, about once. Every hit is registered.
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
  // Where the free-space trace starts (laser frame; the sensor unless thinned), and whether the
  // beam traces free space at all (not when its thinned start lies beyond its end).
  std::array<double, LaserScan::kMaxBeams> start_x{};
  std::array<double, LaserScan::kMaxBeams> start_y{};
  std::array<bool, LaserScan::kMaxBeams> ray{};
  std::array<bool, LaserScan::kMaxBeams> hit{};
  double reach_m = 0.0;  // longest beam, for growing the map window
  bool thinned = false;  // rays traced as exact segments from their start (see above)
};

// thin_rays with cell_m: the thinning above; without, every beam is traced from the sensor.
void PrepareRegistrationBeams(const LaserScan& scan, const RangeLimits& limits,
                              bool no_return_clears, bool thin_rays, double cell_m,
                              RegistrationBeams& out);

// Grows the map window to hold the scan, then traces every beam from the laser pose.
void RegisterScan(OccupancyGrid& map, const RegistrationBeams& beams, const Pose2D& laser_pose);

}  // namespace doa::slam
