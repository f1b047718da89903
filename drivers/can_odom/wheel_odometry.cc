#include "drivers/can_odom/wheel_odometry.h"

#include <algorithm>
#include <cmath>

namespace doa::can_odom {
namespace {

// Difference of two wrapping int32 counters: modular arithmetic in uint32 then reinterpreted,
// so 2147483647 → −2147483648 is +1 mm.
std::int32_t WrappedDelta(std::int32_t now, std::int32_t before) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(now) -
                                   static_cast<std::uint32_t>(before));
}

}  // namespace

Pose2D IntegrateDifferentialDrive(const Pose2D& pose, double left_m, double right_m,
                                  double track_width_m) {
  const double ds = 0.5 * (right_m + left_m);
  const double dtheta = (right_m - left_m) / track_width_m;
  // Chord of the arc: length ds·sinc(Δθ/2), direction θ + Δθ/2.
  const double half = 0.5 * dtheta;
  const double chord = std::abs(half) < 1e-9 ? ds : ds * std::sin(half) / half;
  const double heading = pose.yaw_rad + half;
  return {pose.x_m + chord * std::cos(heading), pose.y_m + chord * std::sin(heading),
          NormalizeAngleRad(pose.yaw_rad + dtheta)};
}

WheelOdometryIntegrator::WheelOdometryIntegrator(const WheelOdometryOptions& options)
    : options_(options) {}

void WheelOdometryIntegrator::Reset(const Pose2D& origin) {
  has_baseline_ = false;
  rejected_run_ = 0;
  stale_episode_ = false;
  origin_ = origin;
  latest_ = OdometrySample{};
  latest_.pose = origin;
}

bool WheelOdometryIntegrator::AddEvent(const OdometryEvent& event) {
  switch (event.kind) {
    case OdometryEvent::Kind::kWheelOdometers:
      return AddOdometers(event.stamp_ns, event.left_mm, event.right_mm);
    case OdometryEvent::Kind::kBodyVelocity:
      AddVelocity(event.stamp_ns, event.linear_velocity_mps, event.angular_velocity_radps);
      return false;
    default:
      return false;
  }
}

bool WheelOdometryIntegrator::AddOdometers(std::int64_t stamp_ns, std::int32_t left_mm,
                                           std::int32_t right_mm) {
  ++stats_.odometer_frames;
  if (!has_baseline_) {
    has_baseline_ = true;
    last_left_mm_ = left_mm;
    last_right_mm_ = right_mm;
    last_stamp_ns_ = stamp_ns;
    last_change_ns_ = stamp_ns;
    latest_ = OdometrySample{stamp_ns, origin_, 0.0, 0.0};
    return true;
  }
  if (stamp_ns < last_stamp_ns_) {
    ++stats_.stamp_regressions;
    return false;
  }
  const double dt_s = static_cast<double>(stamp_ns - last_stamp_ns_) * 1e-9;
  const double left_m = WrappedDelta(left_mm, last_left_mm_) * 1e-3 * options_.left_scale;
  const double right_m = WrappedDelta(right_mm, last_right_mm_) * 1e-3 * options_.right_scale;
  const double bound_m =
      options_.max_wheel_speed_mps * std::max(dt_s, options_.min_plausibility_dt_s);
  if (std::abs(left_m) > bound_m || std::abs(right_m) > bound_m) {
    ++stats_.rejected_jumps;
    // Consecutive rejections that are plausible relative to each other mean the counters
    // jumped for good (base restart): re-baseline on them rather than rejecting forever.
    bool agrees = false;
    if (rejected_run_ > 0) {
      const double run_dt_s = static_cast<double>(stamp_ns - rejected_stamp_ns_) * 1e-9;
      const double run_bound_m =
          options_.max_wheel_speed_mps * std::max(run_dt_s, options_.min_plausibility_dt_s);
      agrees = std::abs(WrappedDelta(left_mm, rejected_left_mm_) * 1e-3) <= run_bound_m &&
               std::abs(WrappedDelta(right_mm, rejected_right_mm_) * 1e-3) <= run_bound_m;
    }
    rejected_run_ = agrees ? rejected_run_ + 1 : 1;
    rejected_left_mm_ = left_mm;
    rejected_right_mm_ = right_mm;
    rejected_stamp_ns_ = stamp_ns;
    if (rejected_run_ >= options_.rebaseline_after_rejections) {
      ++stats_.rebaselines;
      rejected_run_ = 0;
      last_left_mm_ = left_mm;
      last_right_mm_ = right_mm;
      last_stamp_ns_ = stamp_ns;
      last_change_ns_ = stamp_ns;
      latest_.stamp_ns = stamp_ns;
      latest_.linear_velocity_mps = 0.0;
      latest_.angular_velocity_radps = 0.0;
      return true;
    }
    return false;
  }
  rejected_run_ = 0;
  ++stats_.integrated_frames;
  const Pose2D before = latest_.pose;
  latest_.pose =
      IntegrateDifferentialDrive(before, left_m, right_m, options_.effective_track_width_m);
  latest_.stamp_ns = stamp_ns;
  if (dt_s > 0.0) {
    latest_.linear_velocity_mps = 0.5 * (left_m + right_m) / dt_s;
    latest_.angular_velocity_radps = (right_m - left_m) / options_.effective_track_width_m / dt_s;
  }
  if (left_mm != last_left_mm_ || right_mm != last_right_mm_) {
    last_change_ns_ = stamp_ns;
    stale_episode_ = false;
  }
  last_left_mm_ = left_mm;
  last_right_mm_ = right_mm;
  last_stamp_ns_ = stamp_ns;
  CrossCheck(stamp_ns);
  return true;
}

void WheelOdometryIntegrator::AddVelocity(std::int64_t stamp_ns, double linear_mps,
                                          double angular_radps) {
  ++stats_.velocity_frames;
  has_velocity_ = true;
  velocity_stamp_ns_ = stamp_ns;
  base_linear_mps_ = linear_mps;
  base_angular_radps_ = angular_radps;
  // A moving base whose odometers have not changed for a while: the 0x311 stream is stale.
  if (has_baseline_ && std::abs(linear_mps) > options_.moving_threshold_mps &&
      stamp_ns - last_change_ns_ > options_.stale_odometer_ns && !stale_episode_) {
    ++stats_.stale_odometer_episodes;
    stale_episode_ = true;
  }
}

void WheelOdometryIntegrator::CrossCheck(std::int64_t stamp_ns) {
  if (!has_velocity_) return;
  const std::int64_t age = stamp_ns - velocity_stamp_ns_;
  if (age < -options_.velocity_max_age_ns || age > options_.velocity_max_age_ns) return;
  if (std::abs(latest_.linear_velocity_mps - base_linear_mps_) > options_.velocity_mismatch_mps) {
    ++stats_.linear_velocity_mismatches;
  }
  if (std::abs(latest_.angular_velocity_radps - base_angular_radps_) >
      options_.velocity_mismatch_radps) {
    ++stats_.angular_velocity_mismatches;
  }
}

}  // namespace doa::can_odom
