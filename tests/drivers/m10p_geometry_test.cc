#include "drivers/m10p/m10p_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/laser_scan.h"

namespace doa::m10p {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(M10pGeometryTest, InterpolationCountsAllSlots) {
  EXPECT_DOUBLE_EQ(PointPacketAngleCdeg(1000, 0, 75), 1000.0);
  EXPECT_DOUBLE_EQ(PointPacketAngleCdeg(1000, 15, 75), 1300.0);
  // A packet starting at 359° wraps inside: its 40th of 60 points lies at 9°.
  EXPECT_NEAR(PointPacketAngleCdeg(35900, 40, 60), 900.0, 1e-9);
}

TEST(M10pGeometryTest, RotationSenseMirrorsTheAngle) {
  M10pGeometry cw;
  cw.clockwise = true;
  M10pGeometry ccw;
  ccw.clockwise = false;
  EXPECT_NEAR(PacketAngleToScanAngleRad(ccw, 9000.0), kPi / 2, 1e-12);
  EXPECT_NEAR(PacketAngleToScanAngleRad(cw, 9000.0), -kPi / 2, 1e-12);
  cw.angle_offset_deg = 180.0;
  EXPECT_NEAR(PacketAngleToScanAngleRad(cw, 0.0), kPi, 1e-12);
  EXPECT_NEAR(PacketAngleToScanAngleRad(cw, 4500.0), 3 * kPi / 4, 1e-12);
}

TEST(M10pGeometryTest, InverseMappingRoundTrips) {
  std::mt19937 prng(42);
  std::uniform_real_distribution<double> packet(0.0, 35999.999);
  std::uniform_real_distribution<double> offset(-180.0, 180.0);
  for (bool clockwise : {true, false}) {
    for (int i = 0; i < 500; ++i) {
      M10pGeometry geometry;
      geometry.clockwise = clockwise;
      geometry.angle_offset_deg = offset(prng);
      const double cdeg = packet(prng);
      const double scan = PacketAngleToScanAngleRad(geometry, cdeg, 12.0);
      EXPECT_GT(scan, -kPi - 1e-12);
      EXPECT_LE(scan, kPi + 1e-12);
      const double back = ScanAngleToPacketAngleCdeg(geometry, scan, 12.0);
      const double diff = std::remainder(back - cdeg, 36000.0);
      EXPECT_NEAR(diff, 0.0, 1e-6) << cdeg << " clockwise " << clockwise;
    }
  }
}

TEST(M10pGeometryTest, DistanceWordsMapToTheRangeConventions) {
  M10pGeometry geometry;
  EXPECT_EQ(DistanceWordToRangeM(geometry, 0xFFFF), kNoReturnRange);
  EXPECT_TRUE(std::isnan(DistanceWordToRangeM(geometry, 100)));    // 0.1 m < 0.15 m
  EXPECT_TRUE(std::isnan(DistanceWordToRangeM(geometry, 30000)));  // 30 m > 25 m
  EXPECT_FLOAT_EQ(DistanceWordToRangeM(geometry, 1500), 1.5F);
  EXPECT_TRUE(std::isnan(DistanceWordToRangeM(geometry, 0x8000 | 1500)));  // 34.268 m
  geometry.high_reflection_mode = true;
  EXPECT_FLOAT_EQ(DistanceWordToRangeM(geometry, 0x8000 | 1500), 1.5F);
  EXPECT_EQ(DistanceWordToRangeM(geometry, 0xFFFF), kNoReturnRange);
}

TEST(M10pGeometryTest, RangeEncodingIsTheInverseForWriters) {
  M10pGeometry geometry;
  EXPECT_EQ(RangeMToDistanceWord(geometry, kNoReturnRange), 0xFFFF);
  EXPECT_EQ(RangeMToDistanceWord(geometry, kInvalidRange), 0xFFFF);
  EXPECT_EQ(RangeMToDistanceWord(geometry, 1.2345), 1235);  // rounded to mm
  EXPECT_EQ(RangeMToDistanceWord(geometry, 80.0), 0xFFFE);
  geometry.high_reflection_mode = true;
  EXPECT_EQ(RangeMToDistanceWord(geometry, 80.0), 0x7FFF);
}

TEST(M10pGeometryTest, PointTimesEndOneTransmissionBeforeTheStamp) {
  // 158-byte packet: 3.16 ms on the wire at 500000 baud, 8N1.
  EXPECT_EQ(TransmissionTimeNs(158), 3'160'000);
  const std::int64_t stamp = 1'000'000'000;
  const std::int64_t period = 24 * 69 * 50'000;  // 50 µs per point with 69 points
  EXPECT_EQ(PointSampleTimeNs(stamp, 158, 68, 69, period), stamp - 3'160'000);
  EXPECT_EQ(PointSampleTimeNs(stamp, 158, 0, 69, period), stamp - 3'160'000 - 68 * 50'000);
}

}  // namespace
}  // namespace doa::m10p
