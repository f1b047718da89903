// The lidar thread: bytes from a ByteSource (serial port, fd/pty, replay) through the M10P
// decoder (parser + scan assembler) and the backlog restamper into the scan channel to the SLAM
// thread. Counts bytes, scans, parser resynchronisations, read errors and drops; never blocks on
// the SLAM thread (except in a lossless replay, where waiting is the point).
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include "common/laser_scan.h"
#include "daemon/channel.h"
#include "daemon/health.h"
#include "drivers/m10p/backlog_restamper.h"
#include "drivers/m10p/byte_source.h"
#include "drivers/m10p/m10p_decoder.h"

namespace doa::daemon {

// A revolution as it travels to the SLAM thread: with the CLOCK_MONOTONIC time it was
// completed, from which its wait for odometry is measured (its own stamps may be a replay's).
struct ReceivedScan {
  LaserScan scan;
  std::int64_t received_wall_ns = 0;
};

struct LidarReaderOptions {
  m10p::ScanAssemblerOptions assembler;
  m10p::BacklogRestamperOptions restamper;
  std::chrono::milliseconds read_timeout{50};
  bool lossless = false;  // wait for room in the channel instead of dropping
};

class LidarReader final : private m10p::ScanSink {
 public:
  LidarReader(std::unique_ptr<m10p::ByteSource> source, const LidarReaderOptions& options,
              Channel<ReceivedScan>& scans, LidarHealth& health);

  // The thread body: returns once `stop` is set (after RequestShutdown) or the stream ended.
  void Run(const std::atomic<bool>& stop);
  // Wakes a blocked read; thread-safe.
  void RequestShutdown() { source_->RequestShutdown(); }

  // The byte stream ended (file, pipe or pty closed; replay finished): set before Run returns.
  bool ended() const { return ended_.load(std::memory_order_acquire); }
  const std::atomic<bool>& ended_flag() const { return ended_; }
  std::string Describe() const { return source_->Describe(); }
  // The most recent read error (empty if none): for the I/O thread's log, not the hot path.
  std::string LastError() const;

 private:
  void OnScan(const LaserScan& scan) override;
  void PublishCounters();

  std::unique_ptr<m10p::ByteSource> source_;
  LidarReaderOptions options_;
  Channel<ReceivedScan>& scans_;
  LidarHealth& health_;
  m10p::M10pDecoder decoder_;
  // Between the decoder and OnScan: revolutions that arrived in a backlog get their sample
  // times back before the SLAM thread looks up odometry at them.
  m10p::BacklogRestamper restamper_;
  const std::atomic<bool>* stop_ = nullptr;
  ReceivedScan outgoing_;  // the copy handed to the channel (16 kB: not on the stack)
  std::atomic<bool> ended_{false};
  mutable std::mutex error_mutex_;
  std::string last_error_;
};

}  // namespace doa::daemon
