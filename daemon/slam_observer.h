// What the live view and the recorder see of the SLAM thread: after every processed scan the
// worker calls its observer with the scan, the result and the filter (for the particle cloud).
// An observer runs on the SLAM thread, so it copies what it needs into its own bounded buffer
// (a seqlock, a drop-newest ring) and returns: it never waits, allocates, logs or throws.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "common/laser_scan.h"
#include "common/pose2d.h"

namespace doa::slam {
class ParticleFilter;
}

namespace doa::daemon {

struct ScanOutcome {
  std::int64_t stamp_ns = 0;  // the scan's first_stamp_ns (the filter's reading stamp)
  Pose2D map_pose;            // best particle, map frame
  Pose2D odometry_pose;       // odometry at the same stamp
  bool updated = false;       // this scan triggered a filter update
  double factor = 0.0;        // a of the last update
  double neff = 0.0;          // Neff after the last update
  std::uint64_t updates = 0;
  std::uint64_t readings = 0;
};

class SlamObserver {
 public:
  virtual ~SlamObserver() = default;
  virtual void OnScan(const ScanOutcome& outcome, const LaserScan& scan,
                      const slam::ParticleFilter& filter) = 0;
};

// Hands each scan to up to two observers (the live view and the recorder).
class SlamObservers final : public SlamObserver {
 public:
  void Add(SlamObserver* observer) {
    if (count_ < observers_.size() && observer != nullptr) observers_[count_++] = observer;
  }
  bool empty() const { return count_ == 0; }
  void OnScan(const ScanOutcome& outcome, const LaserScan& scan,
              const slam::ParticleFilter& filter) override {
    for (std::size_t i = 0; i < count_; ++i) observers_[i]->OnScan(outcome, scan, filter);
  }

 private:
  std::array<SlamObserver*, 2> observers_{};
  std::size_t count_ = 0;
};

}  // namespace doa::daemon
