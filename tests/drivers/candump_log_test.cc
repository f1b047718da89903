#include "drivers/can_odom/candump_log.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace doa::can_odom {
namespace {

TEST(CandumpLogTest, FormatsTheCanUtilsLine) {
  CanFrame frame;
  frame.stamp_ns = 1'700'000'000'123'456'789;
  frame.id = 0x311;
  frame.dlc = 8;
  frame.data = {0x00, 0x00, 0x03, 0xE8, 0x00, 0x00, 0x03, 0xF2};
  EXPECT_EQ(FormatCandumpLine(frame, "can0"), "(1700000000.123456) can0 311#000003E8000003F2");
  frame.extended_id = true;
  frame.id = 0x1ABCDE0F;
  frame.dlc = 2;
  EXPECT_EQ(FormatCandumpLine(frame, "vcan0"), "(1700000000.123456) vcan0 1ABCDE0F#0000");
  frame.dlc = 0;
  frame.extended_id = false;
  frame.id = 0x7FF;
  frame.stamp_ns = 5'000;
  EXPECT_EQ(FormatCandumpLine(frame, "can1"), "(0.000005) can1 7FF#");
}

TEST(CandumpLogTest, RejectsFramesItCannotWrite) {
  CanFrame frame;
  frame.id = 0x800;  // too large for a standard id
  EXPECT_EQ(FormatCandumpLine(frame, "can0"), "");
  frame.id = 0x100;
  frame.stamp_ns = -1;
  EXPECT_EQ(FormatCandumpLine(frame, "can0"), "");
  frame.stamp_ns = 0;
  frame.dlc = 9;
  EXPECT_EQ(FormatCandumpLine(frame, "can0"), "");
  frame.dlc = 0;
  EXPECT_EQ(FormatCandumpLine(frame, "has space"), "");
}

TEST(CandumpLogTest, ParsesLinesAndNamesTheBadField) {
  auto parsed = ParseCandumpLine("(1700000000.123456) can0 311#000003E8000003F2\r");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_EQ(parsed->kind, LineKind::kFrame);
  EXPECT_EQ(parsed->interface_name, "can0");
  EXPECT_EQ(parsed->frame.stamp_ns, 1'700'000'000'123'456'000);
  EXPECT_EQ(parsed->frame.id, 0x311U);
  EXPECT_EQ(parsed->frame.dlc, 8);
  EXPECT_EQ(parsed->frame.data[3], 0xE8);

  EXPECT_EQ(ParseCandumpLine("")->kind, LineKind::kBlank);
  EXPECT_EQ(ParseCandumpLine("(1.000000) can0 123#R")->kind, LineKind::kUnsupported);
  EXPECT_EQ(ParseCandumpLine("(1.000000) can0 123##1AB")->kind, LineKind::kUnsupported);

  const auto bad_id = ParseCandumpLine("(1.000000) can0 31#00");
  ASSERT_FALSE(bad_id.ok());
  EXPECT_NE(bad_id.error().message.find("CAN id"), std::string::npos) << bad_id.error().message;
  const auto bad_data = ParseCandumpLine("(1.000000) can0 311#0");
  ASSERT_FALSE(bad_data.ok());
  EXPECT_NE(bad_data.error().message.find("data"), std::string::npos);
  const auto bad_stamp = ParseCandumpLine("1.000000 can0 311#00");
  ASSERT_FALSE(bad_stamp.ok());
  EXPECT_NE(bad_stamp.error().message.find("stamp"), std::string::npos);
  EXPECT_FALSE(ParseCandumpLine("(1.0) can0 311#00 extra").ok());
  // asc2log / candump -x append the direction.
  const auto with_direction = ParseCandumpLine("(1797309075.792370) can0 211#000000000000FC00 R");
  ASSERT_TRUE(with_direction.ok()) << with_direction.error().message;
  EXPECT_EQ(with_direction->frame.data[6], 0xFC);
  EXPECT_TRUE(ParseCandumpLine("(1.000000) can0 211#00 T").ok());
  EXPECT_FALSE(ParseCandumpLine("(99999999999.0) can0 311#00").ok());
}

TEST(CandumpLogTest, BadLineIsAnErrorWithItsNumberOrACountedSkip) {
  const std::string text =
      "(1.000000) can0 311#0000000100000002\n"
      "(1.020000) can0 3X1#00\n"
      "(1.040000) can0 221#0000000000000000\n";
  const auto strict = ParseCandumpLog(text, "odom.candump");
  ASSERT_FALSE(strict.ok());
  EXPECT_EQ(strict.error().message.rfind("odom.candump:2: ", 0), 0U) << strict.error().message;
  const auto lenient = ParseCandumpLog(text, "odom.candump", {.skip_bad_lines = true});
  ASSERT_TRUE(lenient.ok());
  EXPECT_EQ(lenient->frames.size(), 2U);
  EXPECT_EQ(lenient->bad_lines, 1U);
}

TEST(CandumpLogTest, WriteThenReadRoundTripsEveryFrame) {
  std::mt19937 prng(42);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> dlc(0, 8);
  std::uniform_int_distribution<std::uint32_t> std_id(0, kMaxStandardId);
  std::uniform_int_distribution<std::uint32_t> ext_id(0, kMaxExtendedId);
  std::vector<CanFrame> frames;
  std::int64_t stamp_us = 1'700'000'000'000'000;
  for (int i = 0; i < 300; ++i) {
    CanFrame frame;
    stamp_us += 1 + byte(prng) * 100;
    frame.stamp_ns = stamp_us * 1000;  // the format keeps microseconds
    frame.extended_id = (i % 7 == 0);
    frame.id = frame.extended_id ? ext_id(prng) : std_id(prng);
    frame.dlc = static_cast<std::uint8_t>(dlc(prng));
    for (std::size_t b = 0; b < frame.dlc; ++b)
      frame.data[b] = static_cast<std::uint8_t>(byte(prng));
    frames.push_back(frame);
  }
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("candump_roundtrip_" + std::to_string(::getpid()) + ".log"))
                               .string();
  ASSERT_TRUE(WriteCandumpFile(path, frames, "can0").ok());
  const auto log = ReadCandumpFile(path);
  ASSERT_TRUE(log.ok()) << log.error().message;
  EXPECT_EQ(log->frames, frames);

  auto reader = CandumpFileReader::Open(path);
  ASSERT_TRUE(reader.ok());
  std::size_t count = 0;
  while (true) {
    auto next = reader->Next();
    ASSERT_TRUE(next.ok()) << next.error().message;
    if (!next->has_value()) break;
    ASSERT_LT(count, frames.size());
    EXPECT_EQ(**next, frames[count]);
    ++count;
  }
  EXPECT_EQ(count, frames.size());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace doa::can_odom
