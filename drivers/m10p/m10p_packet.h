// LSlidar M10P serial packets: protocol constants, the decoded packet types and byte-exact
// encoders (data packet, 188-byte device-information packet, host commands). Facts from
// ../shared/protocols/m10p-serial.md; every multi-byte field is big-endian, no checksum.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace doa::m10p {

inline constexpr std::uint8_t kHeader0 = 0xA5;
inline constexpr std::uint8_t kHeader1 = 0x5A;
inline constexpr std::uint8_t kTail0 = 0xFA;
inline constexpr std::uint8_t kTail1 = 0xFB;

// Data packet layout: header(2) length(2) start angle(2) motor speed(2) n distances(2n)
// time stamp(10) tail(2), so length = 20 + 2n.
inline constexpr std::size_t kDataPacketOverheadBytes = 20;
inline constexpr std::size_t kDistancesOffset = 8;
inline constexpr std::size_t kTimestampBytes = 10;
// At least one point; the protocol says to reject lengths above 180 (normal is 158..168).
inline constexpr std::size_t kMinDataPacketBytes = kDataPacketOverheadBytes + 2;
inline constexpr std::size_t kMaxDataPacketBytes = 180;
inline constexpr std::size_t kMaxPointsPerPacket =
    (kMaxDataPacketBytes - kDataPacketOverheadBytes) / 2;  // 80

// Bytes 2..3 = 0x55 0x00 mark the 188-byte device-information packet; host commands share
// that frame size and the A5 5A 55 prefix.
inline constexpr std::uint8_t kDeviceInfoMarker0 = 0x55;
inline constexpr std::uint8_t kDeviceInfoMarker1 = 0x00;
inline constexpr std::size_t kDeviceInfoPacketBytes = 188;
inline constexpr std::size_t kDeviceInfoAngleCorrectionOffset = 173;  // u16 sign-magnitude
inline constexpr std::size_t kCommandFrameBytes = 188;
inline constexpr std::size_t kMaxPacketBytes = kDeviceInfoPacketBytes;

inline constexpr std::uint16_t kNoReturnWord = 0xFFFF;  // distance word of a point without return
inline constexpr std::uint16_t kHighReflectionFlag = 0x8000;
inline constexpr std::uint16_t kFullCircleCdeg = 36000;
inline constexpr std::uint16_t kPacketSpanCdeg = 1500;  // 15° per packet, 24 per revolution

// The packet's trailing time stamp, meaningful only with a GPS/time source attached.
struct PacketTimestamp {
  std::uint8_t year_since_2000 = 0;
  std::uint8_t month = 0;
  std::uint8_t day = 0;
  std::uint8_t hour = 0;
  std::uint8_t minute = 0;
  std::uint8_t second = 0;
  std::uint16_t millisecond = 0;
  std::uint16_t microsecond = 0;

  friend bool operator==(const PacketTimestamp&, const PacketTimestamp&) = default;
};

// One decoded data packet. Distances are the raw words: 0xFFFF = no return; in high-reflection
// mode bit 15 is a reflectivity flag and the distance is the low 15 bits (see m10p_geometry.h).
struct DataPacket {
  std::uint16_t length_bytes = 0;
  std::uint16_t start_angle_cdeg = 0;  // 0.01°, modulo 36000 (the lidar's own rotation angle)
  std::uint16_t motor_speed = 0;       // vendor unit, about 3460..3490 when healthy
  std::uint16_t point_count = 0;
  std::array<std::uint16_t, kMaxPointsPerPacket> distance_words{};
  PacketTimestamp timestamp;

  std::span<const std::uint16_t> distances() const {
    return std::span<const std::uint16_t>(distance_words.data(), point_count);
  }
};

// The device-information packet; only the angle correction has documented meaning.
struct DeviceInfoPacket {
  std::int16_t angle_correction_cdeg = 0;  // decoded from sign-magnitude bytes 173..174
  std::array<std::uint8_t, kDeviceInfoPacketBytes> raw{};
};

// Writes one data packet into `out`. Returns the bytes written (20 + 2·n), or 0 when the input
// cannot form a valid packet: n = 0 or n > kMaxPointsPerPacket, start angle >= 36000, or `out`
// too small. Never allocates.
std::size_t EncodeDataPacket(std::uint16_t start_angle_cdeg, std::uint16_t motor_speed,
                             std::span<const std::uint16_t> distance_words,
                             const PacketTimestamp& timestamp, std::span<std::uint8_t> out);

// Writes a 188-byte device-information packet: A5 5A 55 00, `payload` bytes (may be empty)
// copied from offset 4 up to offset 172, the sign-magnitude angle correction at 173..174,
// zeros elsewhere, FA FB at 186..187. Returns 188, or 0 when `out` is too small, `payload` is
// longer than 169 bytes or |angle_correction_cdeg| > 32767.
std::size_t EncodeDeviceInfoPacket(int angle_correction_cdeg, std::span<const std::uint8_t> payload,
                                   std::span<std::uint8_t> out);

// Host → lidar commands (188-byte frames, no checksum).
enum class Command : std::uint8_t {
  kStart,              // start rotating and streaming
  kStop,               // stop streaming
  kStopMotor,          // stop motor and data
  kFilterNone,         // firmware point filter off
  kFilterNormal,       // firmware point filter, normal
  kFilterNearRange,    // firmware point filter, near-range
  kRequestDeviceInfo,  // ask for one device-information packet
};

std::array<std::uint8_t, kCommandFrameBytes> EncodeCommand(Command command);

// Sign-magnitude 0.01° angle correction of the device-information packet (bit 15 = negative).
std::int16_t DecodeSignMagnitudeCdeg(std::uint8_t high, std::uint8_t low);

}  // namespace doa::m10p
