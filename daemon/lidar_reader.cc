#include "daemon/lidar_reader.h"

#include <array>
#include <cstdint>
#include <span>

#include "common/monotonic_clock.h"

namespace doa::daemon {

LidarReader::LidarReader(std::unique_ptr<m10p::ByteSource> source,
                         const LidarReaderOptions& options, Channel<ReceivedScan>& scans,
                         LidarHealth& health)
    : source_(std::move(source)),
      options_(options),
      scans_(scans),
      health_(health),
      decoder_(options.assembler),
      restamper_(*this, options.restamper) {}

void LidarReader::Run(const std::atomic<bool>& stop) {
  stop_ = &stop;
  // 4 kB is ~70 ms of M10P traffic: more than a read ever returns at 58 kB/s.
  std::array<std::uint8_t, 4096> buffer{};
  while (!stop.load(std::memory_order_relaxed)) {
    health_.heartbeat.Add();
    Result<m10p::ByteRead> read = source_->Read(buffer, options_.read_timeout);
    if (!read.ok()) {
      health_.read_errors.Add();
      {
        const std::lock_guard<std::mutex> lock(error_mutex_);
        last_error_ = read.error().message;
      }
      // The source reconnects by itself; a decoder state from before the gap is stale.
      decoder_.Reset();
      restamper_.Reset();
      continue;
    }
    if (read->status == m10p::ReadStatus::kData) {
      health_.bytes.Add(read->bytes);
      decoder_.Feed(std::span<const std::uint8_t>(buffer.data(), read->bytes), read->stamp_ns,
                    restamper_);
      PublishCounters();
    } else if (read->status == m10p::ReadStatus::kTimeout) {
      // Nothing arrived for a read timeout, so nothing is queued behind a held revolution.
      restamper_.ReleaseAll();
      PublishCounters();
    } else if (read->status == m10p::ReadStatus::kEndOfStream) {
      decoder_.Flush(restamper_);
      restamper_.ReleaseAll();
      PublishCounters();
      ended_.store(true, std::memory_order_release);
      return;
    } else if (read->status == m10p::ReadStatus::kShutdown) {
      return;
    }
  }
}

void LidarReader::OnScan(const LaserScan& scan) {
  outgoing_.scan = scan;
  outgoing_.received_wall_ns = MonotonicNowNs();
  if (options_.lossless) {
    if (!scans_.push_waiting(outgoing_, *stop_)) return;
  } else if (!scans_.try_push(outgoing_)) {
    health_.scan_drops.Set(scans_.drops());
  }
  health_.scans.Add();
  health_.last_scan_wall_ns.Set(outgoing_.received_wall_ns);
}

void LidarReader::PublishCounters() {
  const m10p::ParserStats& parser = decoder_.parser().stats();
  health_.parse_errors.Set(parser.resyncs);
  health_.discarded_bytes.Set(parser.discarded_bytes);
  health_.short_scans.Set(decoder_.assembler().stats().short_scans_dropped);
  health_.gaps.Set(decoder_.assembler().stats().gaps);
  health_.restamped.Set(restamper_.stats().restamped_scans);
  health_.restamp_max_ns.Set(restamper_.stats().max_shift_ns);
}

std::string LidarReader::LastError() const {
  const std::lock_guard<std::mutex> lock(error_mutex_);
  return last_error_;
}

}  // namespace doa::daemon
