#include "slam/scan_registration.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace doa::slam {

namespace {

// Traced rays stay at most this many cells apart. A thinned ray visits every cell its segment
// passes through (OccupancyGrid::AddVisitsAlongSegment), and no cell fits between two segments
// less than a cell apart without touching one of them.
constexpr double kMaxRaySpacingCells = 1.0;

// The last cells before a beam's end are traced at the scan's full density: they decide whether
// the cells in front of a wall read free, and there the thinned weights' variance (a cell
// crossed by one ray of weight 2^j or by none) shows in the map (measured: simulator office
// and doors, 4 seeds each, ATE 0.043 / 0.048 m without, 0.033 / 0.030 m with, as untraced).
// Consecutive beams ending within a cell of each other cross the same last cells (their fan is
// under a cell wide there), so one of them traces them for the group, weighted by its size.
constexpr double kFullDensityCells = 3.0;

// The scan's mean angular step between consecutive beams, rad (0 for fewer than two beams).
double AngularStepRad(const LaserScan& scan, std::uint32_t n) {
  if (n < 2) return 0.0;
  const double span =
      std::abs(static_cast<double>(scan.angle_rad[n - 1]) - static_cast<double>(scan.angle_rad[0]));
  return span / static_cast<double>(n - 1);
}

}  // namespace

void PrepareRegistrationBeams(const LaserScan& scan, const RangeLimits& limits,
                              bool no_return_clears, bool thin_rays, double cell_m,
                              RegistrationBeams& out) {
  out.count = 0;
  out.reach_m = 0.0;
  out.pieces = 0;
  const std::uint32_t n = std::min<std::uint32_t>(scan.beam_count, LaserScan::kMaxBeams);
  const double step_rad = thin_rays ? AngularStepRad(scan, n) : 0.0;
  out.thinned = step_rad > 0.0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const float raw = scan.range_m[i];
    double d = 0.0;
    bool hit = false;
    if (std::isinf(raw) && raw > 0.0F) {
      if (!no_return_clears) continue;
      d = limits.max_urange_m;
    } else {
      const double r = static_cast<double>(raw);
      // GMapping: skip r > maxRange, r == 0 and NaN; clip to the usable range (no hit there).
      if (!(r > 0.0) || !(r <= limits.max_range_m)) continue;
      hit = r < limits.max_urange_m;
      d = std::min(r, limits.max_urange_m);
    }
    const double a = static_cast<double>(scan.angle_rad[i]);
    const std::uint32_t k = out.count++;
    out.end_x[k] = d * std::cos(a);
    out.end_y[k] = d * std::sin(a);
    out.length_m[k] = d;
    out.scan_index[k] = i;
    out.hit[k] = hit;
    out.ray[k] = true;
    out.piece_first[k] = 0;
    out.piece_count[k] = 1;
    out.reach_m = std::max(out.reach_m, d);
  }
  if (!out.thinned) return;

  // ρ(j) = rho_unit_m / 2^(j+1); ray 0 stands for all n rays near the sensor, so its level is
  // the first with 2^k ≥ n and it is traced from the sensor.
  const double rho_unit_m = kMaxRaySpacingCells * cell_m / step_rad;
  const int top_level = static_cast<int>(std::bit_width(n > 1 ? n - 1 : 1U));
  const std::uint32_t max_weight = std::max<std::uint32_t>(n, 1);
  const double group_d2 = cell_m * cell_m;
  std::uint32_t group_begin = 0;
  for (std::uint32_t k = 0; k < out.count; ++k) {
    // Consecutive beams whose ends lie within a cell of the group's first end form a group.
    const std::uint32_t g = group_begin;
    if (k + 1 >= out.count || out.scan_index[k + 1] != out.scan_index[k] + 1 ||
        (out.end_x[k + 1] - out.end_x[g]) * (out.end_x[k + 1] - out.end_x[g]) +
                (out.end_y[k + 1] - out.end_y[g]) * (out.end_y[k + 1] - out.end_y[g]) >=
            group_d2) {
      out.group_size[g] = static_cast<std::uint16_t>(k + 1 - g);
      group_begin = k + 1;
    } else {
      out.group_size[k + 1] = 0;
    }
  }
  for (std::uint32_t k = 0; k < out.count; ++k) {
    if (out.group_size[k] > 0) group_begin = k;
    // The group's middle beam carries its last cells.
    const std::uint32_t group_size = out.group_size[group_begin];
    const bool carries_end = k == group_begin + group_size / 2;
    const std::uint32_t i = out.scan_index[k];
    const double d = out.length_m[k];
    const double ux = out.end_x[k] / d;
    const double uy = out.end_y[k] / d;
    const int level = i == 0 ? top_level : std::min(std::countr_zero(i), top_level);
    const double near_m = std::max(0.0, d - kFullDensityCells * cell_m);
    const double rho_m = level == top_level ? 0.0 : rho_unit_m / std::ldexp(1.0, level + 1);
    const bool traces_far = rho_m < near_m;
    const double start_m = traces_far ? rho_m : near_m;
    const double stop_m = carries_end ? d : near_m;
    out.start_x[k] = start_m * ux;
    out.start_y[k] = start_m * uy;
    out.stop_x[k] = stop_m * ux;
    out.stop_y[k] = stop_m * uy;
    out.ray[k] = stop_m > start_m;
    out.piece_first[k] = static_cast<std::uint16_t>(out.pieces);
    if (!out.ray[k]) continue;
    const double span_m = stop_m - start_m;
    // Pieces j = level … 1 of weight 2^j end at ρ(j − 1), the rest up to the last cells has
    // weight 1, and the last cells the group's size.
    if (traces_far) {
      for (int j = level; j >= 0; --j) {
        const double end_m = j == 0 ? near_m : std::min(near_m, rho_unit_m / std::ldexp(1.0, j));
        if (end_m <= start_m) continue;
        out.piece_end[out.pieces] = (end_m - start_m) / span_m;
        out.piece_weight[out.pieces] =
            static_cast<std::uint16_t>(std::min<std::uint32_t>(1U << j, max_weight));
        ++out.pieces;
      }
    }
    if (carries_end) {
      out.piece_end[out.pieces] = 2.0;
      out.piece_weight[out.pieces] = static_cast<std::uint16_t>(group_size);
      ++out.pieces;
    }
    out.piece_count[k] = static_cast<std::uint8_t>(out.pieces - out.piece_first[k]);
  }
}

void RegisterScan(OccupancyGrid& map, const RegistrationBeams& beams, const Pose2D& laser_pose) {
  const int lx = map.CellIndex(laser_pose.x_m);
  const int ly = map.CellIndex(laser_pose.y_m);
  const int reach = static_cast<int>(std::ceil(beams.reach_m * map.inv_delta())) + 2;
  map.EnsureWindow(
      OccupancyGrid::WindowCovering(map.window(), lx - reach, ly - reach, lx + reach, ly + reach));
  const double c = std::cos(laser_pose.yaw_rad);
  const double s = std::sin(laser_pose.yaw_rad);
  // Free space first, then the hits in scan order through one tile cursor (a visit count is a
  // sum, so the order only matters to a cell's running mean, which sees its hits in scan order
  // either way).
  for (std::uint32_t b = 0; b < beams.count; ++b) {
    if (!beams.ray[b]) continue;
    if (beams.thinned) {
      const double sx = laser_pose.x_m + c * beams.start_x[b] - s * beams.start_y[b];
      const double sy = laser_pose.y_m + s * beams.start_x[b] + c * beams.start_y[b];
      const double ex = laser_pose.x_m + c * beams.stop_x[b] - s * beams.stop_y[b];
      const double ey = laser_pose.y_m + s * beams.stop_x[b] + c * beams.stop_y[b];
      if (beams.piece_count[b] == 1) {
        map.AddVisitsAlongSegment(sx, sy, ex, ey, beams.piece_weight[beams.piece_first[b]]);
      } else {
        const std::uint32_t p = beams.piece_first[b];
        map.AddVisitsAlongSegment(sx, sy, ex, ey, &beams.piece_end[p], &beams.piece_weight[p],
                                  beams.piece_count[b]);
      }
      continue;
    }
    const double ex = laser_pose.x_m + c * beams.end_x[b] - s * beams.end_y[b];
    const double ey = laser_pose.y_m + s * beams.end_x[b] + c * beams.end_y[b];
    // GMapping's gridLine from the sensor's cell.
    map.AddVisitsAlongRay(lx, ly, map.CellIndex(ex), map.CellIndex(ey));
  }
  OccupancyGrid::HitWriter hits(map);
  for (std::uint32_t b = 0; b < beams.count; ++b) {
    if (!beams.hit[b]) continue;
    const double ex = laser_pose.x_m + c * beams.end_x[b] - s * beams.end_y[b];
    const double ey = laser_pose.y_m + s * beams.end_x[b] + c * beams.end_y[b];
    hits.Add(map.CellIndex(ex), map.CellIndex(ey), ex, ey);
  }
}

}  // namespace doa::slam
