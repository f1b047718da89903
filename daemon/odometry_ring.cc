#include "daemon/odometry_ring.h"

#include <cmath>

#include "common/monotonic_clock.h"

namespace doa::daemon {

OdometryRing::OdometryRing(std::size_t capacity) : samples_(capacity < 2 ? 2 : capacity) {}

bool OdometryRing::Push(const OdometrySample& sample) {
  if (count_ > 0 && sample.stamp_ns <= Newest().stamp_ns) {
    ++rejected_;
    return false;
  }
  if (count_ == samples_.size()) {
    first_ = Index(1);  // overwrite the oldest
  } else {
    ++count_;
  }
  samples_[Index(count_ - 1)] = sample;
  return true;
}

OdometryAt OdometryRing::At(std::int64_t stamp_ns) const {
  if (count_ == 0) return {};
  if (stamp_ns > Newest().stamp_ns) return {OdometryLookup::kNotYet, {}};
  if (stamp_ns < Oldest().stamp_ns) return {OdometryLookup::kTooOld, {}};
  // Binary search for the first sample with stamp >= stamp_ns (exists: Newest qualifies).
  std::size_t low = 0;
  std::size_t high = count_ - 1;
  while (low < high) {
    const std::size_t mid = low + (high - low) / 2;
    if (samples_[Index(mid)].stamp_ns < stamp_ns) {
      low = mid + 1;
    } else {
      high = mid;
    }
  }
  const OdometrySample& after = samples_[Index(low)];
  if (after.stamp_ns == stamp_ns) return {OdometryLookup::kExact, after.pose};
  const OdometrySample& before = samples_[Index(low - 1)];  // low > 0: stamp > Oldest
  return {OdometryLookup::kInterpolated, InterpolateOdometry(before, after, stamp_ns)};
}

OdometryAt OdometryRing::Extrapolate(std::int64_t stamp_ns) const {
  if (count_ == 0) return {};
  const OdometryAt inside = At(stamp_ns);
  if (inside.lookup == OdometryLookup::kInterpolated || inside.lookup == OdometryLookup::kExact) {
    return inside;
  }
  if (inside.lookup == OdometryLookup::kTooOld) return inside;
  return {OdometryLookup::kInterpolated, ExtrapolateOdometry(Newest(), stamp_ns)};
}

Pose2D ExtrapolateOdometry(const OdometrySample& sample, std::int64_t stamp_ns) {
  const double dt_s = NsToSeconds(stamp_ns - sample.stamp_ns);
  const double v = sample.linear_velocity_mps;
  const double w = sample.angular_velocity_radps;
  const double dyaw = w * dt_s;
  Pose2D delta;
  if (std::abs(dyaw) < 1e-9) {
    delta = {v * dt_s, 0.0, dyaw};
  } else {
    // Arc of radius v/w: chord in the body frame of the starting pose.
    const double radius_m = v / w;
    delta = {radius_m * std::sin(dyaw), radius_m * (1.0 - std::cos(dyaw)), dyaw};
  }
  return Compose(sample.pose, delta);
}

Pose2D InterpolateOdometry(const OdometrySample& a, const OdometrySample& b,
                           std::int64_t stamp_ns) {
  const double t =
      static_cast<double>(stamp_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  return Interpolate(a.pose, b.pose, t);
}

}  // namespace doa::daemon
