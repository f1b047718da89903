#include "drivers/m10p/m10p_parser.h"

#include <algorithm>
#include <cstring>

namespace doa::m10p {
namespace {

std::uint16_t GetBe16(const std::uint8_t* in) {
  return static_cast<std::uint16_t>((in[0] << 8) | in[1]);
}

// Data packets must hold at least one point, an even number of distance bytes and stay within
// the protocol's 180-byte bound.
bool IsPlausibleDataLength(std::size_t length) {
  return length >= kMinDataPacketBytes && length <= kMaxDataPacketBytes && length % 2 == 0;
}

}  // namespace

void M10pParser::Reset() {
  state_ = State::kSeekHeader0;
  size_ = 0;
  expected_ = 0;
  pending_begin_ = 0;
  pending_size_ = 0;
  discarding_ = false;
}

std::size_t M10pParser::Parse(std::span<const std::uint8_t> bytes, ParseEvent* event) {
  *event = ParseEvent::kNone;
  std::size_t consumed = 0;
  while (true) {
    // Bytes of a rejected candidate come first: they preceded the new input on the wire.
    if (pending_begin_ < pending_size_) {
      const ParseEvent completed = Step(pending_[pending_begin_++]);
      if (pending_begin_ == pending_size_) pending_begin_ = pending_size_ = 0;
      if (completed != ParseEvent::kNone) {
        *event = completed;
        return consumed;
      }
      continue;
    }
    if (consumed == bytes.size()) return consumed;
    const std::uint8_t* next = bytes.data() + consumed;
    const std::size_t available = bytes.size() - consumed;

    if (state_ == State::kSeekHeader0) {
      // Skip garbage in one go.
      const void* header = std::memchr(next, kHeader0, available);
      const std::size_t skip =
          header == nullptr
              ? available
              : static_cast<std::size_t>(static_cast<const std::uint8_t*>(header) - next);
      if (skip > 0) {
        stats_.bytes += skip;
        Discard(skip);
        consumed += skip;
        continue;
      }
    } else if (state_ == State::kBody && expected_ - size_ > 1) {
      // Copy the body in bulk, all but the last byte, which Step() checks with the tail.
      const std::size_t take = std::min(available, expected_ - size_ - 1);
      std::memcpy(buf_.data() + size_, next, take);
      size_ += take;
      stats_.bytes += take;
      consumed += take;
      continue;
    }
    ++stats_.bytes;
    ++consumed;
    const ParseEvent completed = Step(*next);
    if (completed != ParseEvent::kNone) {
      *event = completed;
      return consumed;
    }
  }
}

ParseEvent M10pParser::Step(std::uint8_t byte) {
  switch (state_) {
    case State::kSeekHeader0:
      if (byte == kHeader0) {
        buf_[0] = byte;
        size_ = 1;
        state_ = State::kSeekHeader1;
      } else {
        Discard(1);
      }
      return ParseEvent::kNone;
    case State::kSeekHeader1:
      if (byte == kHeader1) {
        buf_[size_++] = byte;
        state_ = State::kLength;
        return ParseEvent::kNone;
      }
      Discard(1);  // the lone A5; this byte may itself start a header
      if (byte == kHeader0) {
        buf_[0] = byte;
        size_ = 1;
      } else {
        Discard(1);
        size_ = 0;
        state_ = State::kSeekHeader0;
      }
      return ParseEvent::kNone;
    case State::kLength:
      buf_[size_++] = byte;
      if (size_ < 4) return ParseEvent::kNone;
      if (buf_[2] == kDeviceInfoMarker0 && buf_[3] == kDeviceInfoMarker1) {
        expected_ = kDeviceInfoPacketBytes;
      } else {
        expected_ = GetBe16(buf_.data() + 2);
        if (!IsPlausibleDataLength(expected_)) {
          ++stats_.bad_length;
          Reject();
          return ParseEvent::kNone;
        }
      }
      state_ = State::kBody;
      return ParseEvent::kNone;
    case State::kBody:
      buf_[size_++] = byte;
      if (size_ < expected_) return ParseEvent::kNone;
      if (buf_[expected_ - 2] == kTail0 && buf_[expected_ - 1] == kTail1) return Complete();
      ++stats_.bad_tail;
      Reject();
      return ParseEvent::kNone;
  }
  return ParseEvent::kNone;
}

void M10pParser::Reject() {
  // New pending = candidate bytes after its first one, then whatever was still pending: the
  // first byte of buf_ was taken from the input (or pending) before all of them.
  const std::size_t keep = size_ - 1;
  const std::size_t remaining = pending_size_ - pending_begin_;
  std::memmove(pending_.data() + keep, pending_.data() + pending_begin_, remaining);
  std::memcpy(pending_.data(), buf_.data() + 1, keep);
  pending_begin_ = 0;
  pending_size_ = keep + remaining;
  Discard(1);
  size_ = 0;
  expected_ = 0;
  state_ = State::kSeekHeader0;
}

void M10pParser::Discard(std::size_t count) {
  stats_.discarded_bytes += count;
  if (!discarding_) {
    ++stats_.resyncs;
    discarding_ = true;
  }
}

ParseEvent M10pParser::Complete() {
  discarding_ = false;
  state_ = State::kSeekHeader0;
  const std::size_t length = size_;
  size_ = 0;
  if (length == kDeviceInfoPacketBytes && buf_[2] == kDeviceInfoMarker0 &&
      buf_[3] == kDeviceInfoMarker1) {
    std::copy_n(buf_.begin(), kDeviceInfoPacketBytes, device_info_.raw.begin());
    device_info_.angle_correction_cdeg = DecodeSignMagnitudeCdeg(
        buf_[kDeviceInfoAngleCorrectionOffset], buf_[kDeviceInfoAngleCorrectionOffset + 1]);
    ++stats_.device_info_packets;
    return ParseEvent::kDeviceInfo;
  }
  DataPacket& packet = data_packet_;
  packet.length_bytes = static_cast<std::uint16_t>(length);
  packet.start_angle_cdeg = GetBe16(buf_.data() + 4);
  packet.motor_speed = GetBe16(buf_.data() + 6);
  packet.point_count = static_cast<std::uint16_t>((length - kDataPacketOverheadBytes) / 2);
  const std::uint8_t* d = buf_.data() + kDistancesOffset;
  for (std::size_t i = 0; i < packet.point_count; ++i, d += 2) {
    const std::uint16_t word = GetBe16(d);
    packet.distance_words[i] = word;
    if (word == kNoReturnWord) ++stats_.invalid_points;
  }
  const std::uint8_t* t = buf_.data() + length - 12;
  packet.timestamp.year_since_2000 = t[0];
  packet.timestamp.month = t[1];
  packet.timestamp.day = t[2];
  packet.timestamp.hour = t[3];
  packet.timestamp.minute = t[4];
  packet.timestamp.second = t[5];
  packet.timestamp.millisecond = GetBe16(t + 6);
  packet.timestamp.microsecond = GetBe16(t + 8);
  ++stats_.data_packets;
  return ParseEvent::kDataPacket;
}

}  // namespace doa::m10p
