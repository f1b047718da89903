#include "daemon/odometry_reader.h"

#include "common/monotonic_clock.h"

namespace doa::daemon {

OdometryReader::OdometryReader(std::unique_ptr<can_odom::CanFrameSource> source,
                               const OdometryReaderOptions& options,
                               Channel<OdometrySample>& samples, OdometryHealth& health)
    : source_(std::move(source)),
      options_(options),
      samples_(samples),
      health_(health),
      integrator_(options.integrator) {}

void OdometryReader::Run(const std::atomic<bool>& stop) {
  can_odom::CanFrame frame;
  while (!stop.load(std::memory_order_relaxed)) {
    health_.heartbeat.Add();
    Result<can_odom::ReadStatus> next = source_->Next(frame, options_.read_timeout);
    if (!next.ok()) {
      health_.read_errors.Add();
      const std::lock_guard<std::mutex> lock(error_mutex_);
      last_error_ = next.error().message;
      continue;
    }
    if (*next == can_odom::ReadStatus::kEndOfStream) {
      ended_.store(true, std::memory_order_release);
      return;
    }
    if (*next == can_odom::ReadStatus::kShutdown) return;
    if (*next != can_odom::ReadStatus::kFrame) continue;

    health_.frames.Add();
    const can_odom::OdometryEvent event = protocol_.Decode(frame);
    if (event.kind == can_odom::OdometryEvent::Kind::kMalformed) health_.decode_errors.Add();
    if (integrator_.AddEvent(event)) {
      const OdometrySample& sample = integrator_.latest();
      latest_.Store(sample);
      if (options_.lossless) {
        if (!samples_.push_waiting(sample, stop)) return;
      } else if (!samples_.try_push(sample)) {
        health_.sample_drops.Set(samples_.drops());
      }
      health_.samples.Add();
      health_.last_sample_wall_ns.Set(MonotonicNowNs());
    }
    const can_odom::WheelOdometryStats& stats = integrator_.stats();
    health_.rejected.Set(stats.rejected_jumps + stats.stamp_regressions);
  }
}

std::string OdometryReader::LastError() const {
  const std::lock_guard<std::mutex> lock(error_mutex_);
  return last_error_;
}

}  // namespace doa::daemon
