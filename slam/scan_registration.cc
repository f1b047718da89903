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
  out.thinned = thin_rays;
  const std::uint32_t n = std::min<std::uint32_t>(scan.beam_count, LaserScan::kMaxBeams);
  const double step_rad = thin_rays ? AngularStepRad(scan, n) : 0.0;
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
    double start_m = 0.0;
    if (step_rad > 0.0 && i > 0) {
      const int k = std::countr_zero(i);
      start_m = k >= 30 ? 0.0 : kMaxRaySpacingCells * cell_m / (std::ldexp(1.0, k + 1) * step_rad);
    }
    const double a = static_cast<double>(scan.angle_rad[i]);
    const double c = std::cos(a);
    const double s = std::sin(a);
    const std::uint32_t k = out.count++;
    out.end_x[k] = d * c;
    out.end_y[k] = d * s;
    out.ray[k] = start_m < d;
    out.start_x[k] = start_m * c;
    out.start_y[k] = start_m * s;
    out.hit[k] = hit;
    out.reach_m = std::max(out.reach_m, d);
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
    const double ex = laser_pose.x_m + c * beams.end_x[b] - s * beams.end_y[b];
    const double ey = laser_pose.y_m + s * beams.end_x[b] + c * beams.end_y[b];
    if (beams.thinned) {
      const double sx = laser_pose.x_m + c * beams.start_x[b] - s * beams.start_y[b];
      const double sy = laser_pose.y_m + s * beams.start_x[b] + c * beams.start_y[b];
      map.AddVisitsAlongSegment(sx, sy, ex, ey);
    } else {
      // GMapping's gridLine from the sensor's cell.
      map.AddVisitsAlongRay(lx, ly, map.CellIndex(ex), map.CellIndex(ey));
    }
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
