// GMapping's odometry motion model (GMAPPING-FACTS.md, "Motion model"): the odometry increment
// in the previous odometry pose's frame, perturbed per axis with standard deviations that grow
// with the increment, composed onto the particle's pose.
#pragma once

#include "common/pose2d.h"
#include "slam/filter_config.h"
#include "slam/random.h"

namespace doa::slam {

inline Pose2D SampleMotion(const Pose2D& particle, const Pose2D& odom_previous,
                           const Pose2D& odom_current, const MotionNoise& noise,
                           RandomStream& rng) {
  const Pose2D delta = Between(odom_previous, odom_current);
  const double sxy = 0.3 * noise.srr;
  const double ax = std::abs(delta.x_m);
  const double ay = std::abs(delta.y_m);
  const double at = std::abs(delta.yaw_rad);
  Pose2D noisy = delta;
  noisy.x_m += rng.Gaussian(noise.srr * ax + noise.str * at + sxy * ay);
  noisy.y_m += rng.Gaussian(noise.srr * ay + noise.str * at + sxy * ax);
  noisy.yaw_rad += rng.Gaussian(noise.stt * at + noise.srt * std::sqrt(ax * ax + ay * ay));
  return Compose(particle, noisy);
}

}  // namespace doa::slam
