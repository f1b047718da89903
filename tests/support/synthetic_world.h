// Test support (doa::test_world, linked by tests/ and bench/): a 2D world of wall segments, a
// ray-casting laser and odometry along a path, so the filter's tests and benchmarks can make
// scans from known poses without any data files.
#pragma once

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "common/laser_scan.h"
#include "common/pose2d.h"

namespace doa::slam::testing {

struct Segment {
  double x0, y0, x1, y1;
};

// A 10 m × 7 m room with an inner wall stub and two boxes: enough structure in x, y and θ.
inline std::vector<Segment> RoomWorld() {
  return {
      {-5, -3.5, 5, -3.5}, {5, -3.5, 5, 3.5},    {5, 3.5, -5, 3.5},    {-5, 3.5, -5, -3.5},
      {1, -3.5, 1, -1.0},  {-3, 1, -2, 1},       {-2, 1, -2, 2},       {-2, 2, -3, 2},
      {-3, 2, -3, 1},      {2.5, 1.5, 3.5, 2.0}, {3.5, 2.0, 3.2, 2.8}, {3.2, 2.8, 2.5, 1.5},
  };
}

// A 2 m wide, 40 m long corridor without features: degenerate along x.
inline std::vector<Segment> CorridorWorld() { return {{-20, -1, 20, -1}, {-20, 1, 20, 1}}; }

inline double CastRay(const std::vector<Segment>& world, double ox, double oy, double angle,
                      double max_range) {
  const double dx = std::cos(angle);
  const double dy = std::sin(angle);
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : world) {
    const double ex = s.x1 - s.x0;
    const double ey = s.y1 - s.y0;
    const double denom = dx * ey - dy * ex;
    if (std::abs(denom) < 1e-12) continue;
    const double t = ((s.x0 - ox) * ey - (s.y0 - oy) * ex) / denom;
    const double u = ((s.x0 - ox) * dy - (s.y0 - oy) * dx) / denom;
    if (t > 1e-9 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return best <= max_range ? best : std::numeric_limits<double>::infinity();
}

// A laser scan from `pose`: `beams` beams over 360° (or `fov_rad`), optional range noise.
inline LaserScan MakeScan(const std::vector<Segment>& world, const Pose2D& pose, int beams,
                          double fov_rad = 2.0 * std::numbers::pi, double noise_m = 0.0,
                          std::mt19937* prng = nullptr, std::int64_t stamp_ns = 0) {
  LaserScan scan;
  scan.max_range_m = 20.0F;
  scan.min_range_m = 0.0F;
  scan.first_stamp_ns = scan.last_stamp_ns = stamp_ns;
  std::normal_distribution<double> noise(0.0, noise_m > 0.0 ? noise_m : 1.0);
  const double step = fov_rad / beams;
  for (int i = 0; i < beams; ++i) {
    const double a = -fov_rad / 2.0 + step * i;
    double r = CastRay(world, pose.x_m, pose.y_m, pose.yaw_rad + a, 20.0);
    if (std::isfinite(r) && noise_m > 0.0 && prng != nullptr) r += noise(*prng);
    (void)scan.PushBeam(static_cast<float>(a),
                        std::isfinite(r) ? static_cast<float>(r) : kNoReturnRange);
  }
  return scan;
}

}  // namespace doa::slam::testing
