// One lidar revolution (or one logged laser reading) in the sensor frame, fixed capacity so the
// per-scan path never allocates.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace doa {

// Range conventions for LaserScan::range_m:
//  - finite and > 0: a return at that distance;
//  - kNoReturnRange (+inf): the beam saw nothing within the sensor's range (max-range reading,
//    0xFFFF on the M10P, >= 80 m in CARMEN logs): free space may be inferred along it;
//  - kInvalidRange (NaN): unusable (dropout, below the minimum range, flagged by the driver).
inline constexpr float kNoReturnRange = std::numeric_limits<float>::infinity();
inline constexpr float kInvalidRange = std::numeric_limits<float>::quiet_NaN();

struct LaserScan {
  // 1667 points per M10P revolution; 2048 leaves room for speed variation.
  static constexpr std::size_t kMaxBeams = 2048;

  // CLOCK_MONOTONIC (or log) time of the first and last point of the revolution, so motion
  // during the revolution can be corrected.
  std::int64_t first_stamp_ns = 0;
  std::int64_t last_stamp_ns = 0;
  // Valid window of the sensor, metres.
  float min_range_m = 0.15F;
  float max_range_m = 25.0F;
  std::uint32_t beam_count = 0;
  // Beam angle in the sensor frame, counter-clockwise positive, radians.
  std::array<float, kMaxBeams> angle_rad{};
  std::array<float, kMaxBeams> range_m{};

  // Appends a beam; returns false (and drops it) when the scan is full.
  [[nodiscard]] bool PushBeam(float beam_angle_rad, float beam_range_m) {
    if (beam_count >= kMaxBeams) return false;
    angle_rad[beam_count] = beam_angle_rad;
    range_m[beam_count] = beam_range_m;
    ++beam_count;
    return true;
  }
  void Clear() { beam_count = 0; }
};

}  // namespace doa
