// Wheel odometry at one instant: the integrated pose in the odometry frame plus velocities.
#pragma once

#include <cstdint>

#include "common/pose2d.h"

namespace doa {

struct OdometrySample {
  std::int64_t stamp_ns = 0;  // CLOCK_MONOTONIC or log time of the frame that produced it
  Pose2D pose;                // integrated pose in the odometry frame
  double linear_velocity_mps = 0.0;
  double angular_velocity_radps = 0.0;
};

}  // namespace doa
