// Pairs each decoded lidar revolution with the wheel odometry at its stamp
// (scan.first_stamp_ns, the stamp the filter uses for a reading): the odometry samples that
// bracket the stamp are interpolated. A scan is released as soon as a sample at or after its
// stamp exists, so the result does not depend on how the two streams interleave. Used by the
// simulator's in-process stream and by the replay folder reader, so both give the same pairs.
#pragma once

#include <cstdint>
#include <deque>

#include "common/laser_scan.h"
#include "common/odometry_sample.h"
#include "drivers/m10p/scan_assembler.h"

namespace doa::sim {

struct JoinedScan {
  LaserScan scan;
  Pose2D odometry_pose;  // odometry frame, at scan.first_stamp_ns
};

struct JoinStats {
  std::uint64_t scans_in = 0;
  std::uint64_t scans_out = 0;
  std::uint64_t dropped_before_odometry = 0;  // stamped before the first odometry sample
  std::uint64_t dropped_at_end = 0;           // no odometry after them when the stream ended
  std::uint64_t odometry_samples = 0;
};

class ScanOdometryJoiner final : public m10p::ScanSink {
 public:
  // Odometry samples in stamp order (older or equal stamps than the last are ignored).
  void AddOdometry(const OdometrySample& sample);
  void OnScan(const LaserScan& scan) override;
  // The next scan whose odometry is known, in arrival order; false when none is ready.
  bool PopReady(JoinedScan& out);
  // End of both streams: pending scans without later odometry are dropped and counted.
  void Finish();
  const JoinStats& stats() const { return stats_; }

 private:
  std::deque<LaserScan> pending_;
  std::deque<OdometrySample> odometry_;
  JoinStats stats_;
};

}  // namespace doa::sim
