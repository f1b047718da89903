// The CAN thread: frames from a CanFrameSource (SocketCAN, candump log) through the AgileX
// protocol decoder and the wheel-odometry integrator; every new odometry sample goes into the
// channel to the SLAM thread and into a seqlock the I/O thread extrapolates the pose from.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include "common/odometry_sample.h"
#include "daemon/channel.h"
#include "daemon/health.h"
#include "daemon/seqlock.h"
#include "drivers/can_odom/agilex_protocol.h"
#include "drivers/can_odom/can_frame_source.h"
#include "drivers/can_odom/wheel_odometry.h"

namespace doa::daemon {

struct OdometryReaderOptions {
  can_odom::WheelOdometryOptions integrator;
  std::chrono::milliseconds read_timeout{50};
  bool lossless = false;
};

class OdometryReader {
 public:
  OdometryReader(std::unique_ptr<can_odom::CanFrameSource> source,
                 const OdometryReaderOptions& options, Channel<OdometrySample>& samples,
                 OdometryHealth& health);

  void Run(const std::atomic<bool>& stop);
  void RequestShutdown() { source_->RequestShutdown(); }

  bool ended() const { return ended_.load(std::memory_order_acquire); }
  const std::atomic<bool>& ended_flag() const { return ended_; }
  // The newest sample (generation 0: none yet); any thread.
  const Seqlock<OdometrySample>& latest() const { return latest_; }
  std::string Describe() const { return source_->Describe(); }
  std::string LastError() const;

 private:
  std::unique_ptr<can_odom::CanFrameSource> source_;
  OdometryReaderOptions options_;
  Channel<OdometrySample>& samples_;
  OdometryHealth& health_;
  can_odom::AgilexV2Protocol protocol_;
  can_odom::WheelOdometryIntegrator integrator_;
  Seqlock<OdometrySample> latest_;
  std::atomic<bool> ended_{false};
  mutable std::mutex error_mutex_;
  std::string last_error_;
};

}  // namespace doa::daemon
