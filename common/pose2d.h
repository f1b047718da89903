// A planar pose (x, y, yaw) and the SE(2) algebra every module shares.
#pragma once

#include <cmath>
#include <numbers>

namespace doa {

// Wraps an angle to (-pi, pi].
inline double NormalizeAngleRad(double angle_rad) {
  angle_rad = std::remainder(angle_rad, 2.0 * std::numbers::pi);
  if (angle_rad <= -std::numbers::pi) angle_rad += 2.0 * std::numbers::pi;
  return angle_rad;
}

struct Pose2D {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;

  friend bool operator==(const Pose2D&, const Pose2D&) = default;
};

// a ⊕ b: b expressed in a's frame, composed onto a.
inline Pose2D Compose(const Pose2D& a, const Pose2D& b) {
  const double c = std::cos(a.yaw_rad);
  const double s = std::sin(a.yaw_rad);
  return {a.x_m + c * b.x_m - s * b.y_m, a.y_m + s * b.x_m + c * b.y_m,
          NormalizeAngleRad(a.yaw_rad + b.yaw_rad)};
}

inline Pose2D Inverse(const Pose2D& a) {
  const double c = std::cos(a.yaw_rad);
  const double s = std::sin(a.yaw_rad);
  return {-c * a.x_m - s * a.y_m, s * a.x_m - c * a.y_m, NormalizeAngleRad(-a.yaw_rad)};
}

// a ⊖ b = b⁻¹ ⊕ a: the motion from b to a, expressed in b's frame.
inline Pose2D Between(const Pose2D& from, const Pose2D& to) { return Compose(Inverse(from), to); }

// Linear interpolation of two poses (yaw along the shorter arc); t in [0, 1].
inline Pose2D Interpolate(const Pose2D& a, const Pose2D& b, double t) {
  const double dyaw = NormalizeAngleRad(b.yaw_rad - a.yaw_rad);
  return {a.x_m + t * (b.x_m - a.x_m), a.y_m + t * (b.y_m - a.y_m),
          NormalizeAngleRad(a.yaw_rad + t * dyaw)};
}

}  // namespace doa
