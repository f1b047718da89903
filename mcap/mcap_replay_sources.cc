#include "mcap/mcap_replay_sources.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/monotonic_clock.h"
#include "mcap/robot_log.h"

namespace doa::mcap {

PacedTopic::PacedTopic(std::unique_ptr<McapReader> reader, const io::ReplayClock& clock)
    : reader_(std::move(reader)), clock_(clock) {}

Result<PacedTopic> PacedTopic::Open(const std::string& path, std::string_view topic,
                                    const io::ReplayClock& clock) {
  if (!(clock.speed > 0.0)) return Error{"replay speed must be > 0"};
  ReaderOptions options;
  options.topics = {std::string(topic)};
  auto reader = McapReader::Open(path, options);
  if (!reader.ok()) return reader.error();
  PacedTopic paced(std::move(*reader), clock);
  paced.Advance();
  if (!paced.error_.empty()) return Error{paced.error_};
  paced.first_stamp_ns_ = paced.have_pending_ ? paced.pending_stamp_ns_ : 0;
  return paced;
}

void PacedTopic::Advance() {
  have_pending_ = false;
  if (ended_) return;
  MessageView message;
  Result<bool> next = reader_->Next(message);
  if (!next.ok()) {
    error_ = next.error().message;
    ended_ = true;
    return;
  }
  if (!*next) {
    if (reader_->truncated()) error_ = reader_->source_name() + ": " + reader_->end_note();
    ended_ = true;
    return;
  }
  pending_.assign(message.data.begin(), message.data.end());
  pending_stamp_ns_ = static_cast<std::int64_t>(message.log_time_ns);
  have_pending_ = true;
}

void PacedTopic::Consume() { Advance(); }

std::string PacedTopic::TakeError() {
  std::string error = std::move(error_);
  error_.clear();
  return error;
}

PacedTopic::Step PacedTopic::WaitForNext(std::chrono::milliseconds timeout,
                                         const io::WakeupEvent& wakeup) {
  if (wakeup.signalled()) return Step::kShutdown;
  if (!have_pending_) return error_.empty() ? Step::kEnd : Step::kError;
  if (clock_.pacing == io::Pacing::kRealTime) {
    if (!clock_started_) {
      if (clock_.start_mono_ns == 0) clock_.start_mono_ns = MonotonicNowNs();
      if (clock_.origin_stamp_ns == io::ReplayClock::kUseFirstStamp) {
        clock_.origin_stamp_ns = first_stamp_ns_;
      }
      clock_started_ = true;
    }
    const std::int64_t due_ns = clock_.DueMonoNs(pending_stamp_ns_);
    const std::int64_t wait_ns = due_ns - MonotonicNowNs();
    if (wait_ns > 0) {
      const auto wait_ms = std::min<std::int64_t>((wait_ns + 999'999) / 1'000'000, timeout.count());
      if (io::WaitForFd(-1, POLLIN, wakeup, std::chrono::milliseconds(wait_ms)).result ==
          io::WaitResult::kWoken) {
        return Step::kShutdown;
      }
      if (MonotonicNowNs() < due_ns) return Step::kTimeout;
    }
  }
  return Step::kReady;
}

McapByteSource::McapByteSource(std::string path, PacedTopic topic)
    : path_(std::move(path)), topic_(std::move(topic)) {}

Result<std::unique_ptr<McapByteSource>> McapByteSource::Open(const std::string& path,
                                                             const io::ReplayClock& clock) {
  auto topic = PacedTopic::Open(path, kLidarTopic, clock);
  if (!topic.ok()) return topic.error();
  std::unique_ptr<McapByteSource> source(new McapByteSource(path, std::move(*topic)));
  if (!source->wakeup_.ok()) return Error{"eventfd: " + std::string(std::strerror(errno))};
  return source;
}

Result<m10p::ByteRead> McapByteSource::Read(std::span<std::uint8_t> buffer,
                                            std::chrono::milliseconds timeout) {
  using m10p::ByteRead;
  using m10p::ReadStatus;
  if (buffer.empty()) return Error{path_ + ": Read() needs a non-empty buffer"};
  switch (topic_->WaitForNext(timeout, wakeup_)) {
    case PacedTopic::Step::kShutdown:
      return ByteRead{ReadStatus::kShutdown, 0, MonotonicNowNs()};
    case PacedTopic::Step::kTimeout:
      return ByteRead{ReadStatus::kTimeout, 0, MonotonicNowNs()};
    case PacedTopic::Step::kEnd:
      return ByteRead{ReadStatus::kEndOfStream, 0, MonotonicNowNs()};
    case PacedTopic::Step::kError:
      return Error{topic_->TakeError()};
    case PacedTopic::Step::kReady:
      break;
  }
  const std::span<const std::uint8_t> data = topic_->data();
  const std::size_t n = std::min(buffer.size(), data.size() - delivered_);
  std::copy_n(data.begin() + static_cast<std::ptrdiff_t>(delivered_), n, buffer.begin());
  const std::int64_t stamp_ns =
      topic_->stamp_mode() == io::StampMode::kRecorded ? topic_->stamp_ns() : MonotonicNowNs();
  delivered_ += n;
  if (delivered_ >= data.size()) {
    delivered_ = 0;
    topic_->Consume();
  }
  if (n == 0) return ByteRead{ReadStatus::kTimeout, 0, stamp_ns};  // an empty message
  return ByteRead{ReadStatus::kData, n, stamp_ns};
}

McapFrameSource::McapFrameSource(std::string path, PacedTopic topic)
    : path_(std::move(path)), topic_(std::move(topic)) {}

Result<std::unique_ptr<McapFrameSource>> McapFrameSource::Open(const std::string& path,
                                                               const io::ReplayClock& clock) {
  auto topic = PacedTopic::Open(path, kCanTopic, clock);
  if (!topic.ok()) return topic.error();
  std::unique_ptr<McapFrameSource> source(new McapFrameSource(path, std::move(*topic)));
  if (!source->wakeup_.ok()) return Error{"eventfd: " + std::string(std::strerror(errno))};
  return source;
}

Result<can_odom::ReadStatus> McapFrameSource::Next(can_odom::CanFrame& frame,
                                                   std::chrono::milliseconds timeout) {
  using can_odom::ReadStatus;
  for (;;) {
    switch (topic_->WaitForNext(timeout, wakeup_)) {
      case PacedTopic::Step::kShutdown:
        return ReadStatus::kShutdown;
      case PacedTopic::Step::kTimeout:
        return ReadStatus::kTimeout;
      case PacedTopic::Step::kEnd:
        return ReadStatus::kEndOfStream;
      case PacedTopic::Step::kError:
        return Error{topic_->TakeError()};
      case PacedTopic::Step::kReady:
        break;
    }
    Result<can_odom::CanFrame> decoded = DecodeCanFrame(topic_->data(), topic_->stamp_ns());
    topic_->Consume();
    if (!decoded.ok()) {
      ++stats_.skipped;  // a malformed frame record is skipped and counted, like a bad log line
      continue;
    }
    frame = *decoded;
    if (topic_->stamp_mode() == io::StampMode::kReceive) frame.stamp_ns = MonotonicNowNs();
    ++stats_.frames;
    return ReadStatus::kFrame;
  }
}

Result<McapReplaySources> OpenMcapReplay(const std::string& path, io::ReplayClock clock) {
  auto lidar = McapByteSource::Open(path, clock);
  if (!lidar.ok()) return lidar.error();
  clock.origin_stamp_ns = (*lidar)->first_stamp_ns();
  auto odometry = McapFrameSource::Open(path, clock);
  if (!odometry.ok()) return odometry.error();
  return McapReplaySources{std::move(*lidar), std::move(*odometry)};
}

}  // namespace doa::mcap
