#include "slam/scan_registration.h"

#include <algorithm>
#include <cmath>

namespace doa::slam {

void PrepareRegistrationBeams(const LaserScan& scan, const RangeLimits& limits,
                              bool no_return_clears, int step, RegistrationBeams& out) {
  out.count = 0;
  out.reach_m = 0.0;
  const std::uint32_t stride = static_cast<std::uint32_t>(std::max(step, 1));
  const std::uint32_t n = std::min<std::uint32_t>(scan.beam_count, LaserScan::kMaxBeams);
  for (std::uint32_t i = 0; i < n; i += stride) {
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
  for (std::uint32_t b = 0; b < beams.count; ++b) {
    const double ex = laser_pose.x_m + c * beams.end_x[b] - s * beams.end_y[b];
    const double ey = laser_pose.y_m + s * beams.end_x[b] + c * beams.end_y[b];
    const int ix = map.CellIndex(ex);
    const int iy = map.CellIndex(ey);
    map.AddVisitsAlongRay(lx, ly, ix, iy);
    if (beams.hit[b]) map.AddHit(ix, iy, ex, ey);
  }
}

}  // namespace doa::slam
