#include "drivers/can_odom/candump_frame_source.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/monotonic_clock.h"

namespace doa::can_odom {

CandumpFrameSource::CandumpFrameSource(CandumpFileReader reader, const io::ReplayClock& clock)
    : reader_(std::move(reader)), clock_(clock) {}

Result<std::unique_ptr<CandumpFrameSource>> CandumpFrameSource::Open(
    const std::string& path, const io::ReplayClock& clock, const CandumpReadOptions& options) {
  if (!(clock.speed > 0.0)) return Error{"replay speed must be > 0"};
  Result<CandumpFileReader> reader = CandumpFileReader::Open(path, options);
  if (!reader.ok()) return reader.error();
  std::unique_ptr<CandumpFrameSource> source(
      new CandumpFrameSource(std::move(reader.value()), clock));
  if (!source->wakeup_.ok()) return Error{"eventfd: " + std::string(std::strerror(errno))};
  return source;
}

FrameSourceStats CandumpFrameSource::stats() const {
  return {frames_, reader_.bad_lines() + reader_.unsupported_lines(), 0};
}

Result<ReadStatus> CandumpFrameSource::Next(CanFrame& frame, std::chrono::milliseconds timeout) {
  if (wakeup_.signalled()) return ReadStatus::kShutdown;
  if (!pending_.has_value() && !end_of_stream_) {
    Result<std::optional<CanFrame>> next = reader_.Next();
    if (!next.ok()) return next.error();
    pending_ = *next;
    end_of_stream_ = !pending_.has_value();
  }
  if (!pending_.has_value()) return ReadStatus::kEndOfStream;
  if (clock_.pacing == io::Pacing::kRealTime) {
    if (!clock_started_) {
      if (clock_.start_mono_ns == 0) clock_.start_mono_ns = MonotonicNowNs();
      if (clock_.origin_stamp_ns == io::ReplayClock::kUseFirstStamp) {
        clock_.origin_stamp_ns = pending_->stamp_ns;
      }
      clock_started_ = true;
    }
    const std::int64_t due_ns = clock_.DueMonoNs(pending_->stamp_ns);
    const std::int64_t wait_ns = due_ns - MonotonicNowNs();
    if (wait_ns > 0) {
      const auto wait_ms = std::min<std::int64_t>((wait_ns + 999'999) / 1'000'000, timeout.count());
      if (io::WaitForFd(-1, POLLIN, wakeup_, std::chrono::milliseconds(wait_ms)).result ==
          io::WaitResult::kWoken) {
        return ReadStatus::kShutdown;
      }
      if (MonotonicNowNs() < due_ns) return ReadStatus::kTimeout;
    }
  }
  frame = *pending_;
  if (clock_.stamps == io::StampMode::kReceive) frame.stamp_ns = MonotonicNowNs();
  pending_.reset();
  ++frames_;
  return ReadStatus::kFrame;
}

}  // namespace doa::can_odom
