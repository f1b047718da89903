#include "drivers/m10p/m10p_packet.h"

#include <algorithm>
#include <cstdlib>

namespace doa::m10p {
namespace {

constexpr std::size_t kDeviceInfoPayloadOffset = 4;
constexpr std::size_t kDeviceInfoPayloadMaxBytes =
    kDeviceInfoAngleCorrectionOffset - kDeviceInfoPayloadOffset;  // 169

// Command frame byte positions (m10p-serial.md, "Commands").
constexpr std::size_t kCommandSubOptionOffset = 181;
constexpr std::size_t kCommandCodeOffset = 184;
constexpr std::size_t kCommandParameterOffset = 185;

void PutBe16(std::uint16_t value, std::uint8_t* out) {
  out[0] = static_cast<std::uint8_t>(value >> 8);
  out[1] = static_cast<std::uint8_t>(value & 0xFF);
}

}  // namespace

std::size_t EncodeDataPacket(std::uint16_t start_angle_cdeg, std::uint16_t motor_speed,
                             std::span<const std::uint16_t> distance_words,
                             const PacketTimestamp& timestamp, std::span<std::uint8_t> out) {
  const std::size_t n = distance_words.size();
  if (n == 0 || n > kMaxPointsPerPacket || start_angle_cdeg >= kFullCircleCdeg) return 0;
  const std::size_t length = kDataPacketOverheadBytes + 2 * n;
  if (out.size() < length) return 0;
  std::uint8_t* p = out.data();
  p[0] = kHeader0;
  p[1] = kHeader1;
  PutBe16(static_cast<std::uint16_t>(length), p + 2);
  PutBe16(start_angle_cdeg, p + 4);
  PutBe16(motor_speed, p + 6);
  std::uint8_t* d = p + kDistancesOffset;
  for (std::uint16_t word : distance_words) {
    PutBe16(word, d);
    d += 2;
  }
  d[0] = timestamp.year_since_2000;
  d[1] = timestamp.month;
  d[2] = timestamp.day;
  d[3] = timestamp.hour;
  d[4] = timestamp.minute;
  d[5] = timestamp.second;
  PutBe16(timestamp.millisecond, d + 6);
  PutBe16(timestamp.microsecond, d + 8);
  d[10] = kTail0;
  d[11] = kTail1;
  return length;
}

std::size_t EncodeDeviceInfoPacket(int angle_correction_cdeg, std::span<const std::uint8_t> payload,
                                   std::span<std::uint8_t> out) {
  if (out.size() < kDeviceInfoPacketBytes || payload.size() > kDeviceInfoPayloadMaxBytes ||
      std::abs(angle_correction_cdeg) > 0x7FFF) {
    return 0;
  }
  std::fill_n(out.begin(), kDeviceInfoPacketBytes, std::uint8_t{0});
  out[0] = kHeader0;
  out[1] = kHeader1;
  out[2] = kDeviceInfoMarker0;
  out[3] = kDeviceInfoMarker1;
  std::copy(payload.begin(), payload.end(), out.begin() + kDeviceInfoPayloadOffset);
  std::uint16_t magnitude = static_cast<std::uint16_t>(std::abs(angle_correction_cdeg));
  if (angle_correction_cdeg < 0) magnitude = static_cast<std::uint16_t>(magnitude | 0x8000);
  PutBe16(magnitude, out.data() + kDeviceInfoAngleCorrectionOffset);
  out[kDeviceInfoPacketBytes - 2] = kTail0;
  out[kDeviceInfoPacketBytes - 1] = kTail1;
  return kDeviceInfoPacketBytes;
}

std::array<std::uint8_t, kCommandFrameBytes> EncodeCommand(Command command) {
  std::array<std::uint8_t, kCommandFrameBytes> frame{};
  frame[0] = kHeader0;
  frame[1] = kHeader1;
  frame[2] = 0x55;
  frame[kCommandFrameBytes - 2] = kTail0;
  frame[kCommandFrameBytes - 1] = kTail1;
  std::uint8_t code = 0;
  std::uint8_t parameter = 0;
  std::uint8_t sub_option = 0;
  switch (command) {
    case Command::kStart:
      code = 0x01;
      parameter = 0x01;
      break;
    case Command::kStop:
      code = 0x01;
      parameter = 0x00;
      break;
    case Command::kStopMotor:
      code = 0x03;
      parameter = 0x00;
      break;
    case Command::kFilterNone:
      code = 0x06;
      parameter = 0x01;
      sub_option = 0x0A;
      break;
    case Command::kFilterNormal:
      code = 0x06;
      parameter = 0x01;
      sub_option = 0x0B;
      break;
    case Command::kFilterNearRange:
      code = 0x06;
      parameter = 0x01;
      sub_option = 0x0C;
      break;
    case Command::kRequestDeviceInfo:
      code = 0x08;
      parameter = 0x01;
      break;
  }
  frame[kCommandSubOptionOffset] = sub_option;
  frame[kCommandCodeOffset] = code;
  frame[kCommandParameterOffset] = parameter;
  return frame;
}

std::int16_t DecodeSignMagnitudeCdeg(std::uint8_t high, std::uint8_t low) {
  const int magnitude = ((high & 0x7F) << 8) | low;
  return static_cast<std::int16_t>((high & 0x80) != 0 ? -magnitude : magnitude);
}

}  // namespace doa::m10p
