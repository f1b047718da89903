// Allocation-free M10P byte parser: takes bytes in any fragmentation and yields data packets
// and device-information packets. The protocol has no checksum, so validity is header, a
// plausible length and the FA FB tail; after any rejected candidate the parser re-examines
// every byte after the rejected header, so a good packet hidden behind a truncated one is
// still decoded (resynchronisation on the next A5 5A).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/m10p/m10p_packet.h"

namespace doa::m10p {

struct ParserStats {
  std::uint64_t bytes = 0;                // bytes fed
  std::uint64_t data_packets = 0;         // valid data packets decoded
  std::uint64_t device_info_packets = 0;  // valid 188-byte device-information packets
  std::uint64_t resyncs = 0;              // runs of discarded bytes (garbage, rejected candidates)
  std::uint64_t discarded_bytes = 0;
  std::uint64_t bad_length = 0;      // A5 5A followed by an implausible length field
  std::uint64_t bad_tail = 0;        // length bytes later the tail was not FA FB
  std::uint64_t invalid_points = 0;  // 0xFFFF distance words in decoded data packets
};

enum class ParseEvent : std::uint8_t {
  kNone,        // input exhausted without completing a packet
  kDataPacket,  // data_packet() holds the packet just completed
  kDeviceInfo,  // device_info() holds the packet just completed
};

class M10pParser {
 public:
  enum class State : std::uint8_t {
    kSeekHeader0,  // looking for 0xA5
    kSeekHeader1,  // got 0xA5, want 0x5A
    kLength,       // reading the two length bytes
    kBody,         // reading up to the expected length, then checking the tail
  };

  // Consumes bytes until one packet completes or `bytes` is exhausted. Returns the number of
  // bytes consumed and stores what completed in *event. Call again with the rest of the input
  // (typically: while (!bytes.empty()) { n = Parse(bytes, &e); bytes = bytes.subspan(n); ... }).
  std::size_t Parse(std::span<const std::uint8_t> bytes, ParseEvent* event);

  // Valid after Parse() reported kDataPacket / kDeviceInfo, until the next Parse() call.
  const DataPacket& data_packet() const { return data_packet_; }
  const DeviceInfoPacket& device_info() const { return device_info_; }

  State state() const { return state_; }
  const ParserStats& stats() const { return stats_; }
  // Bytes held inside the parser (a packet in progress plus bytes awaiting re-examination).
  std::size_t buffered_bytes() const { return size_ + (pending_size_ - pending_begin_); }
  // Drops any partial packet (e.g. after a port reopen), keeping the counters.
  void Reset();

 private:
  // Feeds one byte already counted in stats_.bytes; returns the event it completed.
  ParseEvent Step(std::uint8_t byte);
  // Rejects the candidate in buf_: its first byte is discarded, the rest is re-examined.
  void Reject();
  void Discard(std::size_t count);
  ParseEvent Complete();

  State state_ = State::kSeekHeader0;
  std::array<std::uint8_t, kMaxPacketBytes> buf_{};
  std::size_t size_ = 0;
  std::size_t expected_ = 0;
  // Bytes of a rejected candidate that still need to be looked at, consumed before new input.
  std::array<std::uint8_t, kMaxPacketBytes> pending_{};
  std::size_t pending_begin_ = 0;
  std::size_t pending_size_ = 0;
  bool discarding_ = false;
  ParserStats stats_;
  DataPacket data_packet_;
  DeviceInfoPacket device_info_;
};

}  // namespace doa::m10p
