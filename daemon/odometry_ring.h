// The SLAM thread's history of wheel-odometry samples, and the odometry pose at any instant in
// it: each lidar scan needs the odometry at its own stamp, which falls between two 50 Hz CAN
// samples. Fixed capacity (allocated once), single-threaded: the CAN thread hands samples over
// through an SpscQueue and the SLAM thread pushes them here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/odometry_sample.h"
#include "common/pose2d.h"

namespace doa::daemon {

enum class OdometryLookup {
  kInterpolated,  // stamp inside the history: pose interpolated between its two neighbours
  kExact,         // a sample carries exactly this stamp
  kNotYet,        // stamp after the newest sample: wait for more odometry (or extrapolate)
  kTooOld,        // stamp before the oldest sample still held
  kEmpty,         // no sample yet
};

struct OdometryAt {
  OdometryLookup lookup = OdometryLookup::kEmpty;
  Pose2D pose;  // valid for kInterpolated and kExact
};

class OdometryRing {
 public:
  explicit OdometryRing(std::size_t capacity);

  // Appends a sample. A stamp not after the newest one is rejected (false) and counted: the
  // CAN stamps come from one clock, so that means a duplicated or reordered frame.
  bool Push(const OdometrySample& sample);

  OdometryAt At(std::int64_t stamp_ns) const;

  // The pose at stamp_ns by constant-velocity extrapolation from the newest sample (for the
  // odometry-rate pose stream and for scans whose odometry is late); empty ring -> kEmpty.
  OdometryAt Extrapolate(std::int64_t stamp_ns) const;

  bool empty() const { return count_ == 0; }
  std::size_t size() const { return count_; }
  std::size_t capacity() const { return samples_.size(); }
  const OdometrySample& Newest() const { return samples_[Index(count_ - 1)]; }
  const OdometrySample& Oldest() const { return samples_[Index(0)]; }
  std::uint64_t rejected() const { return rejected_; }

 private:
  // i-th sample from the oldest.
  std::size_t Index(std::size_t i) const { return (first_ + i) % samples_.size(); }

  std::vector<OdometrySample> samples_;
  std::size_t first_ = 0;
  std::size_t count_ = 0;
  std::uint64_t rejected_ = 0;
};

// The pose an odometry sample predicts at stamp_ns, integrating its body-frame velocities
// along an arc (exact for constant v and omega).
Pose2D ExtrapolateOdometry(const OdometrySample& sample, std::int64_t stamp_ns);

// Interpolation rule shared with doa-offline: t = (stamp - a) / (b - a), Interpolate() from
// common/pose2d.h (linear in x, y; yaw along the shorter arc).
Pose2D InterpolateOdometry(const OdometrySample& a, const OdometrySample& b, std::int64_t stamp_ns);

}  // namespace doa::daemon
