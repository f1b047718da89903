#include "sim/scan_odometry_join.h"

namespace doa::sim {

void ScanOdometryJoiner::AddOdometry(const OdometrySample& sample) {
  if (!odometry_.empty() && sample.stamp_ns <= odometry_.back().stamp_ns) return;
  odometry_.push_back(sample);
  ++stats_.odometry_samples;
}

void ScanOdometryJoiner::OnScan(const LaserScan& scan) {
  ++stats_.scans_in;
  pending_.push_back(scan);
}

bool ScanOdometryJoiner::PopReady(JoinedScan& out) {
  while (!pending_.empty()) {
    const std::int64_t stamp = pending_.front().first_stamp_ns;
    if (odometry_.empty() || stamp < odometry_.front().stamp_ns) {
      if (odometry_.empty()) return false;  // odometry may still arrive before it
      pending_.pop_front();
      ++stats_.dropped_before_odometry;
      continue;
    }
    if (odometry_.back().stamp_ns < stamp) return false;  // wait for a later sample
    // Keep one sample at or before the stamp: older ones are never needed again (scans come
    // in stamp order).
    while (odometry_.size() >= 2 && odometry_[1].stamp_ns <= stamp) odometry_.pop_front();
    const OdometrySample& a = odometry_[0];
    Pose2D pose = a.pose;
    if (a.stamp_ns < stamp) {
      const OdometrySample& b = odometry_[1];
      const double t =
          static_cast<double>(stamp - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
      pose = Interpolate(a.pose, b.pose, t);
    }
    out.scan = pending_.front();
    out.odometry_pose = pose;
    pending_.pop_front();
    ++stats_.scans_out;
    return true;
  }
  return false;
}

void ScanOdometryJoiner::Finish() {
  stats_.dropped_at_end += pending_.size();
  pending_.clear();
}

}  // namespace doa::sim
