#include "drivers/m10p/scan_assembler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "common/pose2d.h"
#include "drivers/m10p/m10p_decoder.h"
#include "m10p_test_stream.h"

namespace doa::m10p {
namespace {

using testing::CollectingSink;
using testing::MakeTestStream;
using testing::TestStream;

constexpr double kPi = std::numbers::pi;

void FeedStream(M10pDecoder& decoder, const TestStream& stream, ScanSink& sink) {
  for (std::size_t i = 0; i < stream.index.size(); ++i) {
    const std::size_t begin = stream.index[i].offset_bytes;
    const std::size_t end =
        i + 1 < stream.index.size() ? stream.index[i + 1].offset_bytes : stream.bytes.size();
    decoder.Feed(std::span<const std::uint8_t>(stream.bytes.data() + begin, end - begin),
                 stream.index[i].stamp_ns, sink);
  }
}

// Flattens the stream's planned points in order: what the scans must hold, beam by beam.
struct PlannedPoint {
  double angle_rad;
  double range_m;
  std::int64_t sample_ns;
};
std::vector<PlannedPoint> PlannedPoints(const TestStream& stream) {
  std::vector<PlannedPoint> points;
  for (std::size_t i = 0; i < stream.plans.size(); ++i) {
    for (std::size_t k = 0; k < stream.plans[i].point_count; ++k) {
      points.push_back(
          {stream.plans[i].scan_angle_rad[k], stream.ranges_m[i][k], stream.plans[i].sample_ns[k]});
    }
  }
  return points;
}

void ExpectScanHolds(const LaserScan& scan, const std::vector<PlannedPoint>& points,
                     std::size_t first) {
  ASSERT_LE(first + scan.beam_count, points.size());
  EXPECT_EQ(scan.first_stamp_ns, points[first].sample_ns);
  EXPECT_EQ(scan.last_stamp_ns, points[first + scan.beam_count - 1].sample_ns);
  for (std::size_t b = 0; b < scan.beam_count; ++b) {
    const PlannedPoint& p = points[first + b];
    ASSERT_NEAR(scan.angle_rad[b], p.angle_rad, 1e-6) << "beam " << b;
    if (std::isinf(p.range_m)) {
      ASSERT_EQ(scan.range_m[b], kNoReturnRange) << "beam " << b;
    } else {
      ASSERT_NEAR(scan.range_m[b], p.range_m, 0.0005 + 1e-6) << "beam " << b;
    }
  }
}

TEST(ScanAssemblerTest, WholeRevolutionsFromTheWrap) {
  const TestStream stream = MakeTestStream({}, 24 * 3);
  M10pDecoder decoder;
  CollectingSink sink;
  FeedStream(decoder, stream, sink);
  ASSERT_EQ(sink.scans.size(), 2U);  // the third is still open: no wrap seen after it
  decoder.Flush(sink);
  ASSERT_EQ(sink.scans.size(), 3U);
  const auto points = PlannedPoints(stream);
  for (std::size_t s = 0; s < 3; ++s) {
    EXPECT_EQ(sink.scans[s].beam_count, 1667U);
    ExpectScanHolds(sink.scans[s], points, s * 1667);
    EXPECT_FLOAT_EQ(sink.scans[s].min_range_m, 0.15F);
    EXPECT_FLOAT_EQ(sink.scans[s].max_range_m, 25.0F);
  }
  // Consecutive revolutions are one period apart (the writer's nominal 1/12 s).
  EXPECT_EQ(sink.scans[1].first_stamp_ns - sink.scans[0].first_stamp_ns,
            kNominalRevolutionPeriodNs);
  EXPECT_EQ(decoder.assembler().revolution_period_ns(), kNominalRevolutionPeriodNs);
  const ScanAssemblerStats& stats = decoder.assembler().stats();
  EXPECT_EQ(stats.scans, 3U);
  EXPECT_EQ(stats.points, 3U * 1667U);
  EXPECT_EQ(stats.valid_points + stats.no_return_points + stats.out_of_window_points, stats.points);
}

TEST(ScanAssemblerTest, PacketStraddlingZeroIsSplit) {
  StreamWriterOptions options;
  options.start_angle_offset_cdeg = 700;  // packet 23 spans 352°..367° = 352°..7°
  const TestStream stream = MakeTestStream(options, 24 * 2 + 1);
  M10pDecoder decoder;
  CollectingSink sink;
  FeedStream(decoder, stream, sink);
  ASSERT_EQ(sink.scans.size(), 2U);
  // The straddling packet (index 23) has 70 points, 15°/70 apart from 352°: points with
  // 35200 + 1500·k/70 >= 36000, i.e. k >= 38, belong to the next scan.
  const PacketPlan& straddling = stream.plans[23];
  ASSERT_EQ(straddling.start_angle_cdeg, 35200);
  std::size_t before_wrap = 0;
  for (std::size_t i = 0; i < 23; ++i) before_wrap += stream.plans[i].point_count;
  before_wrap += 38;
  EXPECT_EQ(sink.scans[0].beam_count, before_wrap);
  const auto points = PlannedPoints(stream);
  ExpectScanHolds(sink.scans[0], points, 0);
  ExpectScanHolds(sink.scans[1], points, before_wrap);
  EXPECT_EQ(sink.scans[1].beam_count, 1667U);
  // The first beam of the second scan is the first point past 0°: packet angle 0.0857°.
  EXPECT_NEAR(sink.scans[1].angle_rad[0], -(35200.0 + 1500.0 * 38 / 70 - 36000.0) / 18000.0 * kPi,
              1e-6);
}

TEST(ScanAssemblerTest, BothRotationSenses) {
  for (bool clockwise : {true, false}) {
    StreamWriterOptions options;
    options.geometry.clockwise = clockwise;
    options.geometry.angle_offset_deg = 90.0;
    const TestStream stream = MakeTestStream(options, 25);
    ScanAssemblerOptions assembler_options;
    assembler_options.geometry = options.geometry;
    M10pDecoder decoder(assembler_options);
    CollectingSink sink;
    FeedStream(decoder, stream, sink);
    ASSERT_EQ(sink.scans.size(), 1U);
    const LaserScan& scan = sink.scans[0];
    // Packet 6 starts at 90°: clockwise it lies at 90° − 90° = 0, else at 90° + 90° = 180°.
    std::size_t beam = 0;
    for (std::size_t i = 0; i < 6; ++i) beam += stream.plans[i].point_count;
    EXPECT_NEAR(scan.angle_rad[beam], clockwise ? 0.0 : kPi, 1e-6) << "clockwise " << clockwise;
    // Angles advance clockwise (decreasing) or counter-clockwise (increasing) beam to beam.
    const double step =
        NormalizeAngleRad(static_cast<double>(scan.angle_rad[beam + 1] - scan.angle_rad[beam]));
    const double spacing_deg = 15.0 / static_cast<double>(stream.plans[6].point_count);
    EXPECT_NEAR(step, (clockwise ? -1.0 : 1.0) * spacing_deg * kPi / 180.0, 1e-6);
    ExpectScanHolds(scan, PlannedPoints(stream), 0);
  }
}

TEST(ScanAssemblerTest, StartUpFragmentIsDroppedAndCounted) {
  StreamWriterOptions options;
  options.first_packet_index = 23;  // the stream starts in the revolution's last packet
  const TestStream stream = MakeTestStream(options, 1 + 24 + 1);
  M10pDecoder decoder;
  CollectingSink sink;
  FeedStream(decoder, stream, sink);
  ASSERT_EQ(sink.scans.size(), 1U);
  EXPECT_EQ(sink.scans[0].beam_count, 1667U);
  EXPECT_EQ(decoder.assembler().stats().short_scans_dropped, 1U);
}

TEST(ScanAssemblerTest, SilenceEndsTheScanInProgress) {
  const TestStream stream = MakeTestStream({}, 24 + 12);
  M10pDecoder decoder;
  CollectingSink sink;
  for (std::size_t i = 0; i < stream.index.size(); ++i) {
    const std::size_t begin = stream.index[i].offset_bytes;
    const std::size_t end =
        i + 1 < stream.index.size() ? stream.index[i + 1].offset_bytes : stream.bytes.size();
    // Half a second of silence before packet 30.
    const std::int64_t stamp = stream.index[i].stamp_ns + (i >= 30 ? 500'000'000 : 0);
    decoder.Feed(std::span<const std::uint8_t>(stream.bytes.data() + begin, end - begin), stamp,
                 sink);
  }
  decoder.Flush(sink);
  ASSERT_EQ(sink.scans.size(), 3U);
  EXPECT_EQ(decoder.assembler().stats().gaps, 1U);
  std::size_t before_gap = 0;
  std::size_t after_gap = 0;
  for (std::size_t i = 24; i < 36; ++i) {
    (i < 30 ? before_gap : after_gap) += stream.plans[i].point_count;
  }
  EXPECT_EQ(sink.scans[1].beam_count, before_gap);
  EXPECT_EQ(sink.scans[2].beam_count, after_gap);
}

TEST(ScanAssemblerTest, RangeWindowAndHighReflectionMode) {
  std::vector<std::uint16_t> words = {0xFFFF, 100, 30000, 1500, 0x8000 | 1500};
  words.resize(69, 2000);
  for (bool high_reflection : {false, true}) {
    ScanAssemblerOptions options;
    options.geometry.high_reflection_mode = high_reflection;
    options.min_beams_per_scan = 1;
    ScanAssembler assembler(options);
    CollectingSink sink;
    DataPacket packet;
    packet.length_bytes = static_cast<std::uint16_t>(20 + 2 * words.size());
    packet.point_count = static_cast<std::uint16_t>(words.size());
    std::copy(words.begin(), words.end(), packet.distance_words.begin());
    assembler.AddPacket(packet, 1'000'000, sink);
    assembler.Flush(sink);
    ASSERT_EQ(sink.scans.size(), 1U);
    const LaserScan& scan = sink.scans[0];
    EXPECT_EQ(scan.range_m[0], kNoReturnRange);
    EXPECT_TRUE(std::isnan(scan.range_m[1]));
    EXPECT_TRUE(std::isnan(scan.range_m[2]));
    EXPECT_FLOAT_EQ(scan.range_m[3], 1.5F);
    if (high_reflection) {
      EXPECT_FLOAT_EQ(scan.range_m[4], 1.5F);
    } else {
      EXPECT_TRUE(std::isnan(scan.range_m[4]));  // 34.268 m is beyond 25 m
    }
    EXPECT_EQ(assembler.stats().no_return_points, 1U);
    EXPECT_EQ(assembler.stats().out_of_window_points, high_reflection ? 2U : 3U);
  }
}

TEST(ScanAssemblerTest, DeviceAngleCorrectionAppliesOnlyWhenConfigured) {
  std::array<std::uint8_t, kDeviceInfoPacketBytes> info{};
  ASSERT_EQ(EncodeDeviceInfoPacket(-250, {}, info), kDeviceInfoPacketBytes);
  const TestStream stream = MakeTestStream({}, 25);
  for (bool apply : {false, true}) {
    ScanAssemblerOptions options;
    options.geometry.apply_device_angle_correction = apply;
    M10pDecoder decoder(options);
    CollectingSink sink;
    decoder.Feed(info, 0, sink);
    FeedStream(decoder, stream, sink);
    ASSERT_EQ(sink.infos.size(), 1U);
    ASSERT_EQ(sink.scans.size(), 1U);
    const double expected = apply ? -2.5 * kPi / 180.0 : 0.0;  // beam 0 at packet angle 0
    EXPECT_NEAR(sink.scans[0].angle_rad[0], expected, 1e-6);
  }
}

TEST(ScanAssemblerTest, BadStartAngleIsIgnoredAndCounted) {
  ScanAssembler assembler;
  CollectingSink sink;
  DataPacket packet;
  packet.length_bytes = 22;
  packet.point_count = 1;
  packet.start_angle_cdeg = 36000;
  assembler.AddPacket(packet, 0, sink);
  EXPECT_EQ(assembler.stats().bad_angle_packets, 1U);
  assembler.Flush(sink);
  EXPECT_TRUE(sink.scans.empty());
}

}  // namespace
}  // namespace doa::m10p
