#include "slam/cloud_statistics.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace doa::slam {
namespace {

struct Spread {
  double rms_m = 0.0;
  double axis_ratio = 0.0;
};

// Population covariance of n points (x, y) produced by point(i): RMS radius and axis ratio.
template <class PointOf>
Spread SpreadOf(std::size_t n, PointOf point) {
  double mx = 0.0;
  double my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto [x, y] = point(i);
    mx += x;
    my += y;
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0.0;
  double syy = 0.0;
  double sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto [x, y] = point(i);
    sxx += (x - mx) * (x - mx);
    syy += (y - my) * (y - my);
    sxy += (x - mx) * (y - my);
  }
  sxx /= static_cast<double>(n);
  syy /= static_cast<double>(n);
  sxy /= static_cast<double>(n);
  const double half_trace = 0.5 * (sxx + syy);
  const double root = std::sqrt(std::max(0.0, half_trace * half_trace - (sxx * syy - sxy * sxy)));
  const double major = half_trace + root;
  const double minor = std::max(0.0, half_trace - root);
  Spread s;
  s.rms_m = std::sqrt(sxx + syy);
  s.axis_ratio = major > 0.0 ? std::sqrt(minor / major) : 0.0;
  return s;
}

}  // namespace

CloudStatistics ComputeCloudStatistics(const UpdateRecord& update) {
  const auto& p = update.particles;
  CloudStatistics out;
  if (p.empty()) return out;
  using XY = std::pair<double, double>;
  const Spread motion = SpreadOf(p.size(), [&](std::size_t i) {
    return XY{p[i].motion_pose.x_m, p[i].motion_pose.y_m};
  });
  const Spread matched = SpreadOf(p.size(), [&](std::size_t i) {
    return XY{p[i].matched_pose.x_m, p[i].matched_pose.y_m};
  });
  const Spread correction = SpreadOf(p.size(), [&](std::size_t i) {
    return XY{p[i].matched_pose.x_m - p[i].motion_pose.x_m,
              p[i].matched_pose.y_m - p[i].motion_pose.y_m};
  });
  double correction_sum_m = 0.0;
  for (const ParticleRecord& r : p) {
    correction_sum_m +=
        std::hypot(r.matched_pose.x_m - r.motion_pose.x_m, r.matched_pose.y_m - r.motion_pose.y_m);
  }
  out.motion_rms_spread_m = motion.rms_m;
  out.matched_rms_spread_m = matched.rms_m;
  out.mean_correction_m = correction_sum_m / static_cast<double>(p.size());
  out.motion_axis_ratio = motion.axis_ratio;
  out.correction_axis_ratio = correction.axis_ratio;
  return out;
}

}  // namespace doa::slam
