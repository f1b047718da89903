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
// A traced ray stands for the untraced ones beside it: between ρ(j) and ρ(j−1) only every
// 2^j-th ray is traced, so each of its cells there gets 2^j visits. A cell's visit count, and
// with it its occupancy n/v (slam/occupancy_grid.h), then matches the untraced scan's in
// expectation; counting one visit per traced ray instead (measured: simulator office and doors,
// 4 seeds each, ATE 0.062 / 0.055 m against 0.033 / 0.031 m untraced) leaves the noise hits of
// cells near the sensor with so few visits that they read as occupied.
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
  // Thinned (laser frame): where the beam's free-space trace starts — ρ(k) for its level k, or
  // kFullDensityCells before its end when that is nearer the end — and its weight schedule
  // (OccupancyGrid::AddVisitsAlongSegment), pieces [piece_first, piece_first + piece_count)
  // of the flat arrays. The same for every particle: computed once per scan.
  std::array<double, LaserScan::kMaxBeams> start_x{};
  std::array<double, LaserScan::kMaxBeams> start_y{};
  std::array<double, LaserScan::kMaxBeams> stop_x{};  // where the trace stops: the end, or
  std::array<double, LaserScan::kMaxBeams> stop_y{};  // the last cells' start (see .cc)
  std::array<double, LaserScan::kMaxBeams> length_m{};
  std::array<std::uint32_t, LaserScan::kMaxBeams> scan_index{};
  std::array<std::uint16_t, LaserScan::kMaxBeams> group_size{};  // at a group's first beam
  std::array<std::uint16_t, LaserScan::kMaxBeams> piece_first{};
  std::array<std::uint8_t, LaserScan::kMaxBeams> piece_count{};
  static constexpr std::size_t kMaxPieces = 2 * LaserScan::kMaxBeams + 16;
  std::array<double, kMaxPieces> piece_end{};
  std::array<std::uint16_t, kMaxPieces> piece_weight{};
  std::uint32_t pieces = 0;
  std::array<bool, LaserScan::kMaxBeams> ray{};  // traces free space at all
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
