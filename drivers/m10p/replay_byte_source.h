// Plays a replay folder's m10p.bin through the ByteSource interface, one packet region per
// Read() (so each read ends at a packet boundary and carries that packet's recorded stamp —
// the time its last byte arrived), paced by m10p.index in real time or as fast as possible.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/replay_pacing.h"
#include "common/wakeup_event.h"
#include "drivers/m10p/byte_source.h"
#include "drivers/m10p/m10p_stream_writer.h"

namespace doa::m10p {

class ReplayByteSource final : public ByteSource {
 public:
  // Opens `bin_path` and reads the whole index (errors name the index line). Bytes before the
  // first indexed offset (garbage at the start) are delivered with the first packet.
  static Result<std::unique_ptr<ReplayByteSource>> Open(const std::string& bin_path,
                                                        const std::string& index_path,
                                                        const io::ReplayClock& clock = {});
  // The two files of a replay folder: DIR/m10p.bin and DIR/m10p.index.
  static Result<std::unique_ptr<ReplayByteSource>> OpenFolder(const std::string& folder,
                                                              const io::ReplayClock& clock = {});
  ~ReplayByteSource() override;

  Result<ByteRead> Read(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) override;
  void RequestShutdown() override { wakeup_.Signal(); }
  std::string Describe() const override { return "replay " + bin_path_; }

  std::size_t packet_count() const { return index_.size(); }
  std::size_t packets_delivered() const { return next_packet_; }
  // The first recorded stamp (to align a candump source's ReplayClock with this one).
  std::int64_t first_stamp_ns() const { return index_.empty() ? 0 : index_.front().stamp_ns; }

 private:
  ReplayByteSource(int fd, std::string bin_path, std::vector<PacketRecord> index,
                   std::uint64_t file_bytes, const io::ReplayClock& clock);

  int fd_;
  std::string bin_path_;
  std::vector<PacketRecord> index_;
  std::uint64_t file_bytes_;
  io::ReplayClock clock_;
  bool clock_started_ = false;
  std::size_t next_packet_ = 0;    // packet whose region is being delivered
  std::uint64_t next_offset_ = 0;  // next byte of m10p.bin to deliver
  io::WakeupEvent wakeup_;
};

}  // namespace doa::m10p
