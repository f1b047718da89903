// A recording played back through the drivers' source interfaces, so `doa-slamd --replay
// FILE.mcap` runs the same parser, assembler, decoder and integrator as on the robot: the
// /m10p/raw messages come out of an m10p::ByteSource (one message a read, with its recorded
// stamp), the /can/frames messages out of a can_odom::CanFrameSource, both paced by their log
// times on one io::ReplayClock as a replay folder's m10p.bin and odom.candump are. A corrupt
// or truncated file is reported once as a read error, then the stream ends.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/replay_pacing.h"
#include "common/wakeup_event.h"
#include "drivers/can_odom/can_frame_source.h"
#include "drivers/m10p/byte_source.h"
#include "mcap/mcap_reader.h"

namespace doa::mcap {

// Shared by both sources: a reader of one topic with one message read ahead, and the pacing.
class PacedTopic {
 public:
  static Result<PacedTopic> Open(const std::string& path, std::string_view topic,
                                 const io::ReplayClock& clock);
  // The log time of the first message (0 when the topic is empty).
  std::int64_t first_stamp_ns() const { return first_stamp_ns_; }

  enum class Step : std::uint8_t { kReady, kTimeout, kShutdown, kEnd, kError };
  // Waits (up to `timeout`, woken by `wakeup`) until the read-ahead message is due.
  Step WaitForNext(std::chrono::milliseconds timeout, const io::WakeupEvent& wakeup);
  // The read-ahead message (after kReady).
  std::span<const std::uint8_t> data() const { return pending_; }
  std::int64_t stamp_ns() const { return pending_stamp_ns_; }
  void Consume();
  // After kError (once): why.
  std::string TakeError();
  io::StampMode stamp_mode() const { return clock_.stamps; }

 private:
  PacedTopic(std::unique_ptr<McapReader> reader, const io::ReplayClock& clock);
  void Advance();

  std::unique_ptr<McapReader> reader_;
  io::ReplayClock clock_;
  bool clock_started_ = false;
  bool have_pending_ = false;
  bool ended_ = false;
  std::vector<std::uint8_t> pending_;
  std::int64_t pending_stamp_ns_ = 0;
  std::int64_t first_stamp_ns_ = 0;
  std::string error_;
};

class McapByteSource final : public m10p::ByteSource {
 public:
  static Result<std::unique_ptr<McapByteSource>> Open(const std::string& path,
                                                      const io::ReplayClock& clock = {});
  Result<m10p::ByteRead> Read(std::span<std::uint8_t> buffer,
                              std::chrono::milliseconds timeout) override;
  void RequestShutdown() override { wakeup_.Signal(); }
  std::string Describe() const override { return "recording " + path_ + " " + "/m10p/raw"; }
  std::int64_t first_stamp_ns() const { return topic_->first_stamp_ns(); }

 private:
  McapByteSource(std::string path, PacedTopic topic);
  std::string path_;
  std::optional<PacedTopic> topic_;
  std::size_t delivered_ = 0;  // of the pending message (a message larger than the buffer)
  io::WakeupEvent wakeup_;
};

class McapFrameSource final : public can_odom::CanFrameSource {
 public:
  static Result<std::unique_ptr<McapFrameSource>> Open(const std::string& path,
                                                       const io::ReplayClock& clock = {});
  Result<can_odom::ReadStatus> Next(can_odom::CanFrame& frame,
                                    std::chrono::milliseconds timeout) override;
  void RequestShutdown() override { wakeup_.Signal(); }
  can_odom::FrameSourceStats stats() const override { return stats_; }
  std::string Describe() const override { return "recording " + path_ + " /can/frames"; }

 private:
  McapFrameSource(std::string path, PacedTopic topic);
  std::string path_;
  std::optional<PacedTopic> topic_;
  can_odom::FrameSourceStats stats_;
  io::WakeupEvent wakeup_;
};

struct McapReplaySources {
  std::unique_ptr<m10p::ByteSource> lidar;
  std::unique_ptr<can_odom::CanFrameSource> odometry;
};
// Both sources of a recording on one clock: the CAN stream uses the lidar's first stamp as its
// origin, as a replay folder's sources do.
Result<McapReplaySources> OpenMcapReplay(const std::string& path, io::ReplayClock clock);

}  // namespace doa::mcap
