// The I/O thread's pose stream (docs/daemon/control-socket.md, `subscribe`): a scan pose each time
// the SLAM thread publishes a new one, an odometry pose at [output] odometry_pose_rate_hz (the
// latest scan pose carried forward by the odometry since its stamp), and the `pose` reply.
// It numbers and remembers the messages; the caller sends them (control socket, live view).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "common/odometry_sample.h"
#include "daemon/control_protocol.h"
#include "daemon/seqlock.h"
#include "daemon/slam_worker.h"

namespace doa::daemon {

class PosePublisher {
 public:
  // `input_quality`: the quality once a scan pose exists (from the inputs' health); before the
  // first scan pose every message says "none".
  explicit PosePublisher(std::function<PoseQuality()> input_quality)
      : input_quality_(std::move(input_quality)) {}

  // The new scan pose when `latest` changed since the last call, else nothing.
  std::optional<PoseMessage> OnScan(const Seqlock<ScanPose>& latest);
  // The odometry pose when `odometry` changed since the last call and a scan pose exists:
  //   pose = map_pose(scan) ⊕ (odometry(scan) ⊖ odometry(now)).
  std::optional<PoseMessage> OnOdometry(const Seqlock<OdometrySample>& odometry,
                                        const Seqlock<ScanPose>& scan);

  bool has_scan() const { return last_scan_.has_value(); }
  PoseQuality Quality() const { return has_scan() ? input_quality_() : PoseQuality::kNone; }
  // The `pose` reply: the newer of the last scan and odometry poses, at the current quality.
  std::string Reply() const;

 private:
  std::function<PoseQuality()> input_quality_;
  std::uint64_t scan_generation_ = 0;
  std::uint64_t odometry_generation_ = 0;
  std::uint64_t scan_sequence_ = 0;
  std::uint64_t odometry_sequence_ = 0;
  std::optional<PoseMessage> last_scan_;
  std::optional<PoseMessage> last_odometry_;
};

}  // namespace doa::daemon
