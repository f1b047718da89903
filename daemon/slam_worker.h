// The SLAM thread: for each scan from the lidar channel, the odometry at the scan's stamp
// (interpolated in the odometry ring, fed from the CAN channel), then one filter step (motion
// model; scan matching, DOA factor a, fusion, weights, resampling and map update when the robot
// has travelled enough). Publishes the best pose through a seqlock and, on request, a copy of
// the map and trajectory for the I/O thread to write.
//
// A scan whose odometry has not arrived is held up to max_odometry_wait_s (CAN silent -> scans
// held), then dropped or processed with extrapolated odometry by policy, and counted. In a
// lossless replay it waits for as long as the odometry stream has not ended.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>

#include "common/laser_scan.h"
#include "common/odometry_sample.h"
#include "common/pose2d.h"
#include "common/tum_trajectory.h"
#include "daemon/channel.h"
#include "daemon/config.h"
#include "daemon/health.h"
#include "daemon/lidar_reader.h"
#include "daemon/odometry_ring.h"
#include "daemon/resume_state.h"
#include "daemon/seqlock.h"
#include "daemon/slam_observer.h"
#include "slam/degeneracy_source.h"
#include "slam/map_export.h"
#include "slam/particle_filter.h"

namespace doa::daemon {

// The latest scan-rate result: what the I/O thread publishes and extrapolates from.
struct ScanPose {
  std::int64_t stamp_ns = 0;  // the scan's first_stamp_ns (the filter's reading stamp)
  Pose2D map_pose;            // best particle, map frame
  Pose2D odometry_pose;       // odometry at the same stamp (odometry frame)
  std::uint64_t readings = 0;
};

// A copy of the map and the trajectory, rendered on the SLAM thread between two scans.
struct MapSnapshot {
  std::uint64_t request = 0;  // the request it answers
  slam::MapImage image;
  Trajectory trajectory;
  GridTiles tiles;    // the same map cell for cell, for resume.state
  ResumePoint point;  // the best pose at the last reading
};

struct SlamWorkerOptions {
  SyncConfig sync;
  bool lossless = false;  // replay as fast as possible: wait for odometry instead of dropping
};

class SlamWorker {
 public:
  SlamWorker(slam::ParticleFilter& filter, slam::DegeneracySource& source,
             Channel<ReceivedScan>& scans, Channel<OdometrySample>& odometry,
             const SlamWorkerOptions& options, SlamHealth& health);
  ~SlamWorker();
  SlamWorker(const SlamWorker&) = delete;
  SlamWorker& operator=(const SlamWorker&) = delete;

  // Thread body; returns when `stop` is set, or when `lidar_ended` is set and every scan is
  // handled (then finished() is true). `odometry_ended`: no more odometry will come.
  void Run(const std::atomic<bool>& stop, const std::atomic<bool>& lidar_ended,
           const std::atomic<bool>& odometry_ended);

  const Seqlock<ScanPose>& latest() const { return latest_; }
  // Before Run: called after every processed scan (the live view, the recorder).
  void SetObserver(SlamObserver* observer) { observer_ = observer; }
  bool finished() const { return finished_.load(std::memory_order_acquire); }

  // I/O thread: ask for a snapshot (returns the request number), and collect it when ready.
  std::uint64_t RequestSnapshot();
  std::unique_ptr<MapSnapshot> TakeSnapshot();
  // After Run returned (the filter is idle): the snapshot, on the caller's thread.
  std::unique_ptr<MapSnapshot> SnapshotNow();

 private:
  enum class Step { kProcessed, kWaiting, kDropped };
  Step TryProcessPending(bool odometry_ended, std::int64_t now_wall_ns);
  // Moves odometry from the channel into the ring: everything (live), or in a lossless replay
  // only until a sample at or after `stamp_ns` is in (the CAN thread is far ahead there).
  void PullOdometry(std::int64_t stamp_ns);
  void Process(const Pose2D& odometry_pose);
  void ServeSnapshot();

  slam::ParticleFilter& filter_;
  slam::DegeneracySource& source_;
  Channel<ReceivedScan>& scans_;
  Channel<OdometrySample>& odometry_;
  SlamWorkerOptions options_;
  SlamHealth& health_;
  OdometryRing ring_;
  ReceivedScan pending_;
  bool has_pending_ = false;
  Seqlock<ScanPose> latest_;
  std::uint64_t readings_ = 0;
  std::int64_t last_stamp_ns_ = 0;
  std::atomic<bool> finished_{false};
  std::atomic<std::uint64_t> snapshot_requested_{0};
  std::uint64_t snapshot_served_ = 0;
  std::atomic<MapSnapshot*> snapshot_ready_{nullptr};
  SlamObserver* observer_ = nullptr;
};

}  // namespace doa::daemon
