#include "drivers/m10p/m10p_packet.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "drivers/m10p/byte_source.h"

namespace doa::m10p {
namespace {

TEST(M10pPacketTest, DataPacketIsByteExact) {
  const std::array<std::uint16_t, 3> distances = {0x0102, 0xFFFF, 0x1234};
  PacketTimestamp stamp;
  stamp.year_since_2000 = 24;
  stamp.month = 5;
  stamp.day = 6;
  stamp.hour = 7;
  stamp.minute = 8;
  stamp.second = 9;
  stamp.millisecond = 0x0304;
  stamp.microsecond = 0x0506;
  std::array<std::uint8_t, kMaxPacketBytes> out{};
  const std::size_t n = EncodeDataPacket(35990, 3475, distances, stamp, out);
  const std::vector<std::uint8_t> expected = {0xA5, 0x5A, 0x00, 26,  // header, length 20 + 2·3
                                              0x8C, 0x96,            // 35990 cdeg
                                              0x0D, 0x93,            // motor speed 3475
                                              0x01, 0x02, 0xFF, 0xFF, 0x12, 0x34,  // distances
                                              24,   5,    6,    7,    8,    9,
                                              0x03, 0x04, 0x05, 0x06,  // time stamp
                                              0xFA, 0xFB};
  ASSERT_EQ(n, expected.size());
  EXPECT_EQ(std::vector<std::uint8_t>(out.begin(), out.begin() + static_cast<long>(n)), expected);
}

TEST(M10pPacketTest, DataPacketRejectsImpossibleInput) {
  std::array<std::uint8_t, kMaxPacketBytes> out{};
  const std::array<std::uint16_t, 1> one = {1000};
  std::array<std::uint16_t, kMaxPointsPerPacket + 1> too_many{};
  EXPECT_EQ(EncodeDataPacket(36000, 0, one, {}, out), 0U);
  EXPECT_EQ(EncodeDataPacket(0, 0, std::span<const std::uint16_t>{}, {}, out), 0U);
  EXPECT_EQ(EncodeDataPacket(0, 0, too_many, {}, out), 0U);
  EXPECT_EQ(EncodeDataPacket(0, 0, one, {}, std::span<std::uint8_t>(out.data(), 21)), 0U);
  EXPECT_EQ(EncodeDataPacket(0, 0, one, {}, std::span<std::uint8_t>(out.data(), 22)), 22U);
}

TEST(M10pPacketTest, DeviceInfoPacketCarriesSignMagnitudeCorrection) {
  std::array<std::uint8_t, kDeviceInfoPacketBytes> out{};
  const std::array<std::uint8_t, 2> payload = {0x11, 0x22};
  ASSERT_EQ(EncodeDeviceInfoPacket(-300, payload, out), kDeviceInfoPacketBytes);
  EXPECT_EQ(out[0], 0xA5);
  EXPECT_EQ(out[1], 0x5A);
  EXPECT_EQ(out[2], 0x55);
  EXPECT_EQ(out[3], 0x00);
  EXPECT_EQ(out[4], 0x11);
  EXPECT_EQ(out[5], 0x22);
  EXPECT_EQ(out[173], 0x81);  // sign bit + high byte of 300
  EXPECT_EQ(out[174], 0x2C);
  EXPECT_EQ(out[186], 0xFA);
  EXPECT_EQ(out[187], 0xFB);
  EXPECT_EQ(DecodeSignMagnitudeCdeg(out[173], out[174]), -300);
  EXPECT_EQ(DecodeSignMagnitudeCdeg(0x01, 0x2C), 300);
  EXPECT_EQ(EncodeDeviceInfoPacket(40000, {}, out), 0U);
}

TEST(M10pPacketTest, CommandFramesFollowTheProtocolTable) {
  struct Case {
    Command command;
    std::uint8_t sub_option, code, parameter;
  };
  const Case cases[] = {{Command::kStart, 0, 0x01, 0x01},
                        {Command::kStop, 0, 0x01, 0x00},
                        {Command::kStopMotor, 0, 0x03, 0x00},
                        {Command::kFilterNone, 0x0A, 0x06, 0x01},
                        {Command::kFilterNormal, 0x0B, 0x06, 0x01},
                        {Command::kFilterNearRange, 0x0C, 0x06, 0x01},
                        {Command::kRequestDeviceInfo, 0, 0x08, 0x01}};
  for (const Case& c : cases) {
    const auto frame = EncodeCommand(c.command);
    std::array<std::uint8_t, kCommandFrameBytes> expected{};
    expected[0] = 0xA5;
    expected[1] = 0x5A;
    expected[2] = 0x55;
    expected[181] = c.sub_option;
    expected[184] = c.code;
    expected[185] = c.parameter;
    expected[186] = 0xFA;
    expected[187] = 0xFB;
    EXPECT_EQ(frame, expected) << "command " << static_cast<int>(c.command);
  }
}

}  // namespace
}  // namespace doa::m10p
