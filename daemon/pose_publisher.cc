#include "daemon/pose_publisher.h"

namespace doa::daemon {

std::optional<PoseMessage> PosePublisher::OnScan(const Seqlock<ScanPose>& latest) {
  const std::uint64_t generation = latest.Generation();
  if (generation == scan_generation_) return std::nullopt;
  scan_generation_ = generation;
  const ScanPose scan = latest.Load();
  PoseMessage message;
  message.kind = PoseKind::kScan;
  message.sequence = ++scan_sequence_;
  message.stamp_ns = scan.stamp_ns;
  message.pose = scan.map_pose;
  last_scan_ = message;
  last_scan_->quality = Quality();
  return last_scan_;
}

std::optional<PoseMessage> PosePublisher::OnOdometry(const Seqlock<OdometrySample>& odometry,
                                                     const Seqlock<ScanPose>& scan) {
  if (!last_scan_) return std::nullopt;
  const std::uint64_t generation = odometry.Generation();
  if (generation == odometry_generation_) return std::nullopt;
  odometry_generation_ = generation;
  const OdometrySample sample = odometry.Load();
  const ScanPose at_scan = scan.Load();
  PoseMessage message;
  message.kind = PoseKind::kOdometry;
  message.quality = Quality();
  message.sequence = ++odometry_sequence_;
  message.stamp_ns = sample.stamp_ns;
  message.pose = Compose(at_scan.map_pose, Between(at_scan.odometry_pose, sample.pose));
  last_odometry_ = message;
  return message;
}

std::string PosePublisher::Reply() const {
  const PoseMessage* newest = nullptr;
  if (last_scan_) newest = &*last_scan_;
  if (last_odometry_ && (newest == nullptr || last_odometry_->stamp_ns >= newest->stamp_ns)) {
    newest = &*last_odometry_;
  }
  if (newest == nullptr) return FormatPoseLine(PoseMessage{});
  PoseMessage reply = *newest;
  reply.quality = Quality();
  return FormatPoseLine(reply);
}

}  // namespace doa::daemon
