#include "nn/engine/normalize.h"

#include <cmath>

namespace doa::nn {

TokenInput BuildToken(std::span<const Pose2D, kParticles> motion_poses,
                      std::span<const Pose2D, kParticles> matched_poses, float input_scale_per_m) {
  double sum_x = 0.0;
  double sum_y = 0.0;
  double sum_sin = 0.0;
  double sum_cos = 0.0;
  for (const Pose2D& p : motion_poses) {
    sum_x += p.x_m;
    sum_y += p.y_m;
    sum_sin += std::sin(p.yaw_rad);
    sum_cos += std::cos(p.yaw_rad);
  }
  const double gx = sum_x / kParticles;
  const double gy = sum_y / kParticles;
  // atan2(0, 0) = 0: a cloud with no mean direction keeps the world axes.
  const double heading = std::atan2(sum_sin, sum_cos);
  const double c = std::cos(heading);
  const double s = std::sin(heading);
  const double scale = static_cast<double>(input_scale_per_m);

  TokenInput token;
  auto put = [&](int point, const Pose2D& p) {
    const double dx = p.x_m - gx;
    const double dy = p.y_m - gy;
    const auto index = static_cast<std::size_t>(2 * point);
    token.values[index] = static_cast<float>((c * dx + s * dy) * scale);
    token.values[index + 1] = static_cast<float>((c * dy - s * dx) * scale);
  };
  for (int i = 0; i < kParticles; ++i) {
    const auto particle = static_cast<std::size_t>(i);
    put(2 * i, matched_poses[particle]);
    put(2 * i + 1, motion_poses[particle]);
  }
  return token;
}

}  // namespace doa::nn
