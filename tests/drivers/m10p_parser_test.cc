#include "drivers/m10p/m10p_parser.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "m10p_test_stream.h"

namespace doa::m10p {
namespace {

using testing::MakeTestStream;
using testing::TestStream;

struct Decoded {
  std::vector<DataPacket> packets;
  std::vector<DeviceInfoPacket> infos;
};

// Feeds `bytes` in chunks whose sizes come from `next_chunk`.
template <class ChunkFn>
Decoded FeedInChunks(M10pParser& parser, const std::vector<std::uint8_t>& bytes,
                     ChunkFn next_chunk) {
  Decoded out;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    const std::size_t n = std::min(next_chunk(), bytes.size() - pos);
    std::span<const std::uint8_t> chunk(bytes.data() + pos, n);
    pos += n;
    while (true) {
      ParseEvent event = ParseEvent::kNone;
      chunk = chunk.subspan(parser.Parse(chunk, &event));
      if (event == ParseEvent::kDataPacket) out.packets.push_back(parser.data_packet());
      if (event == ParseEvent::kDeviceInfo) out.infos.push_back(parser.device_info());
      if (event == ParseEvent::kNone) break;
    }
  }
  return out;
}

void ExpectPacketsMatch(const std::vector<DataPacket>& packets, const TestStream& stream) {
  ASSERT_EQ(packets.size(), stream.plans.size());
  for (std::size_t i = 0; i < packets.size(); ++i) {
    const DataPacket& got = packets[i];
    const PacketPlan& plan = stream.plans[i];
    ASSERT_EQ(got.start_angle_cdeg, plan.start_angle_cdeg) << "packet " << i;
    ASSERT_EQ(got.point_count, plan.point_count) << "packet " << i;
    ASSERT_EQ(got.motor_speed, 3475);
    for (std::size_t k = 0; k < got.point_count; ++k) {
      const std::uint16_t want = RangeMToDistanceWord({}, stream.ranges_m[i][k]);
      ASSERT_EQ(got.distance_words[k], want) << "packet " << i << " point " << k;
    }
  }
}

TEST(M10pParserTest, OneByteAtATime) {
  const TestStream stream = MakeTestStream({}, 30);
  M10pParser parser;
  const Decoded decoded = FeedInChunks(parser, stream.bytes, [] { return std::size_t{1}; });
  ExpectPacketsMatch(decoded.packets, stream);
  EXPECT_EQ(parser.stats().bytes, stream.bytes.size());
  EXPECT_EQ(parser.stats().data_packets, 30U);
  EXPECT_EQ(parser.stats().resyncs, 0U);
  EXPECT_EQ(parser.stats().discarded_bytes, 0U);
  EXPECT_EQ(parser.buffered_bytes(), 0U);
  EXPECT_EQ(parser.state(), M10pParser::State::kSeekHeader0);
}

TEST(M10pParserTest, RandomSplitsAndWholeBuffer) {
  const TestStream stream = MakeTestStream({}, 60);
  std::mt19937 prng(42);
  std::uniform_int_distribution<std::size_t> size(1, 400);
  for (int trial = 0; trial < 20; ++trial) {
    M10pParser parser;
    ExpectPacketsMatch(FeedInChunks(parser, stream.bytes, [&] { return size(prng); }).packets,
                       stream);
  }
  M10pParser whole;
  ExpectPacketsMatch(FeedInChunks(whole, stream.bytes, [&] { return stream.bytes.size(); }).packets,
                     stream);
}

TEST(M10pParserTest, CountsPointsWithoutReturn) {
  const TestStream stream = MakeTestStream({}, 24);
  std::uint64_t expected = 0;
  for (const auto& ranges : stream.ranges_m) {
    expected += static_cast<std::uint64_t>(
        std::count_if(ranges.begin(), ranges.end(), [](double r) { return std::isinf(r); }));
  }
  M10pParser parser;
  FeedInChunks(parser, stream.bytes, [] { return std::size_t{64}; });
  EXPECT_GT(expected, 0U);
  EXPECT_EQ(parser.stats().invalid_points, expected);
}

// Garbage, truncated packets and bad lengths/tails between good packets: every good packet is
// still decoded and each fault is counted.
TEST(M10pParserTest, EveryGoodPacketSurvivesGarbageAndTruncation) {
  const TestStream stream = MakeTestStream({}, 48);
  std::mt19937 prng(42);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> corrupted;
  std::size_t expected_bad_length = 0;
  std::size_t expected_truncations = 0;
  for (std::size_t i = 0; i < stream.index.size(); ++i) {
    const std::size_t begin = stream.index[i].offset_bytes;
    const std::size_t end =
        i + 1 < stream.index.size() ? stream.index[i + 1].offset_bytes : stream.bytes.size();
    switch (i % 4) {
      case 1:  // random garbage, which may contain A5 by chance
        for (int g = 0; g < 37; ++g) corrupted.push_back(static_cast<std::uint8_t>(byte(prng)));
        break;
      case 2:  // a header with an impossible length
        corrupted.insert(corrupted.end(), {0xA5, 0x5A, 0x03, 0x00, 0x11});
        ++expected_bad_length;
        break;
      case 3:  // the first 90 bytes of a copy of this packet: its tail check must fail
        corrupted.insert(corrupted.end(), stream.bytes.begin() + static_cast<long>(begin),
                         stream.bytes.begin() + static_cast<long>(begin + 90));
        ++expected_truncations;
        break;
      default:
        break;
    }
    corrupted.insert(corrupted.end(), stream.bytes.begin() + static_cast<long>(begin),
                     stream.bytes.begin() + static_cast<long>(end));
  }
  std::uniform_int_distribution<std::size_t> size(1, 300);
  M10pParser parser;
  const Decoded decoded = FeedInChunks(parser, corrupted, [&] { return size(prng); });
  ExpectPacketsMatch(decoded.packets, stream);
  EXPECT_GE(parser.stats().bad_length, expected_bad_length);
  EXPECT_GE(parser.stats().bad_tail, expected_truncations);
  EXPECT_GE(parser.stats().resyncs, expected_bad_length + expected_truncations);
  EXPECT_EQ(parser.stats().bytes, corrupted.size());
}

TEST(M10pParserTest, ATruncatedStreamEndHoldsThePartialPacket) {
  const TestStream stream = MakeTestStream({}, 3);
  std::vector<std::uint8_t> cut(stream.bytes.begin(), stream.bytes.end() - 10);
  M10pParser parser;
  const Decoded decoded = FeedInChunks(parser, cut, [] { return std::size_t{7}; });
  EXPECT_EQ(decoded.packets.size(), 2U);
  EXPECT_EQ(parser.buffered_bytes(), cut.size() - stream.index[2].offset_bytes);
  parser.Reset();
  EXPECT_EQ(parser.buffered_bytes(), 0U);
}

TEST(M10pParserTest, DeviceInfoPacketInTheStream) {
  const TestStream stream = MakeTestStream({}, 4);
  std::array<std::uint8_t, kDeviceInfoPacketBytes> info{};
  ASSERT_EQ(EncodeDeviceInfoPacket(-125, {}, info), kDeviceInfoPacketBytes);
  std::vector<std::uint8_t> bytes(
      stream.bytes.begin(), stream.bytes.begin() + static_cast<long>(stream.index[2].offset_bytes));
  bytes.insert(bytes.end(), info.begin(), info.end());
  bytes.insert(bytes.end(), stream.bytes.begin() + static_cast<long>(stream.index[2].offset_bytes),
               stream.bytes.end());
  M10pParser parser;
  const Decoded decoded = FeedInChunks(parser, bytes, [] { return std::size_t{33}; });
  ExpectPacketsMatch(decoded.packets, stream);
  ASSERT_EQ(decoded.infos.size(), 1U);
  EXPECT_EQ(decoded.infos[0].angle_correction_cdeg, -125);
  EXPECT_EQ(decoded.infos[0].raw, info);
  EXPECT_EQ(parser.stats().device_info_packets, 1U);
  EXPECT_EQ(parser.stats().resyncs, 0U);
}

TEST(M10pParserTest, HeaderLookalikesInsideDistancesDoNotLoseSync) {
  // Distances 0xA55A and a plausible-looking length inside a packet: the parser is in kBody
  // there and must not react; after a bad tail it must re-find the real next header.
  std::array<std::uint16_t, 69> words{};
  std::fill(words.begin(), words.end(), std::uint16_t{0xA55A});
  words[1] = 0x009E;  // "158"
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < 3; ++i) {
    std::array<std::uint8_t, kMaxDataPacketBytes> packet{};
    const std::size_t n =
        EncodeDataPacket(static_cast<std::uint16_t>(1500 * i), 3475, words, {}, packet);
    bytes.insert(bytes.end(), packet.begin(), packet.begin() + static_cast<long>(n));
  }
  // A copy of the start of packet 0, cut short, before everything.
  std::vector<std::uint8_t> stream(bytes.begin(), bytes.begin() + 40);
  stream.insert(stream.end(), bytes.begin(), bytes.end());
  M10pParser parser;
  const Decoded decoded = FeedInChunks(parser, stream, [] { return std::size_t{1}; });
  ASSERT_EQ(decoded.packets.size(), 3U);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(decoded.packets[static_cast<std::size_t>(i)].start_angle_cdeg, 1500 * i);
}

}  // namespace
}  // namespace doa::m10p
