// Differential-drive dead reckoning from cumulative wheel odometers (AgileX 0x311): deltas with
// int32 wrap-around, an effective track width, implausible jumps rejected and counted, and a
// cross-check of the result against the base's own velocity (0x221). No allocation.
#pragma once

#include <cstdint>

#include "common/odometry_sample.h"
#include "common/pose2d.h"
#include "drivers/can_odom/odometry_protocol.h"

namespace doa::can_odom {

struct WheelOdometryOptions {
  // Effective track width b in Δθ = (Δs_r − Δs_l)/b. Skid-steer bases need a calibrated value
  // larger than the geometric one; calibrate by a pure rotation of known angle.
  double effective_track_width_m = 0.5;
  // Metres travelled per odometer metre (wheel radius calibration), per side.
  double left_scale = 1.0;
  double right_scale = 1.0;
  // A wheel step faster than this (over the frame interval, at least min_plausibility_dt_s) is
  // a fault, not motion.
  double max_wheel_speed_mps = 5.0;
  double min_plausibility_dt_s = 0.02;
  // After this many consecutive rejected frames that agree with each other (the base restarted
  // and its counters reset), the integrator re-baselines on them without moving the pose.
  int rebaseline_after_rejections = 3;
  // 0x221 cross-check: a velocity at most this old is compared with the odometer velocity.
  std::int64_t velocity_max_age_ns = 100'000'000;
  double velocity_mismatch_mps = 0.2;
  double velocity_mismatch_radps = 0.3;
  // The base reports motion faster than this while the odometers stay unchanged for longer
  // than stale_odometer_ns: counted once per episode as a stale 0x311 stream.
  double moving_threshold_mps = 0.05;
  std::int64_t stale_odometer_ns = 200'000'000;
};

struct WheelOdometryStats {
  std::uint64_t odometer_frames = 0;
  std::uint64_t integrated_frames = 0;
  std::uint64_t rejected_jumps = 0;
  std::uint64_t rebaselines = 0;
  std::uint64_t stamp_regressions = 0;  // frames older than the previous one: ignored
  std::uint64_t velocity_frames = 0;
  std::uint64_t linear_velocity_mismatches = 0;
  std::uint64_t angular_velocity_mismatches = 0;
  std::uint64_t stale_odometer_episodes = 0;
};

class WheelOdometryIntegrator {
 public:
  explicit WheelOdometryIntegrator(const WheelOdometryOptions& options = {});

  // Feeds a protocol event; returns true when latest() changed (a new odometer sample).
  bool AddEvent(const OdometryEvent& event);
  // Cumulative odometers (int32, wrapping). The first call sets the baseline and yields the
  // origin pose at its stamp. Returns true when latest() changed.
  bool AddOdometers(std::int64_t stamp_ns, std::int32_t left_mm, std::int32_t right_mm);
  // The base's own velocity (0x221): stored for the cross-check.
  void AddVelocity(std::int64_t stamp_ns, double linear_mps, double angular_radps);

  bool has_pose() const { return has_baseline_; }
  // Pose in the odometry frame at the last accepted odometer frame; velocities are the
  // odometer differences over the frame interval.
  const OdometrySample& latest() const { return latest_; }
  const WheelOdometryStats& stats() const { return stats_; }
  // Forgets the baseline; the next odometer frame restarts at `origin`.
  void Reset(const Pose2D& origin = {});

 private:
  void CrossCheck(std::int64_t stamp_ns);

  WheelOdometryOptions options_;
  bool has_baseline_ = false;
  std::int32_t last_left_mm_ = 0;
  std::int32_t last_right_mm_ = 0;
  std::int64_t last_stamp_ns_ = 0;
  std::int64_t last_change_ns_ = 0;  // last frame whose odometers moved
  // A run of rejected frames that agree with each other (a possible counter reset).
  int rejected_run_ = 0;
  std::int32_t rejected_left_mm_ = 0;
  std::int32_t rejected_right_mm_ = 0;
  std::int64_t rejected_stamp_ns_ = 0;
  bool has_velocity_ = false;
  std::int64_t velocity_stamp_ns_ = 0;
  double base_linear_mps_ = 0.0;
  double base_angular_radps_ = 0.0;
  bool stale_episode_ = false;
  Pose2D origin_;
  OdometrySample latest_;
  WheelOdometryStats stats_;
};

// The differential-drive step on its own: the pose after wheels travelled Δs_l, Δs_r, moving
// along the arc of constant curvature (exact for constant wheel speeds over the step).
Pose2D IntegrateDifferentialDrive(const Pose2D& pose, double left_m, double right_m,
                                  double track_width_m);

}  // namespace doa::can_odom
