#include "tools/carmen/carmen_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <string>

namespace doa::carmen {
namespace {

std::string FlaserLine(int beams, double range, const char* stamp) {
  std::string line = "FLASER " + std::to_string(beams);
  for (int i = 0; i < beams; ++i) line += " " + std::to_string(range);
  line += " 1.0 2.0 0.5 1.1 2.1 0.6 ";
  line += stamp;
  line += " host 0.0";
  return line;
}

std::string TempPath(const char* name) {
  return ::testing::TempDir() + "/" + name + std::to_string(::getpid());
}

TEST(CarmenReader, ParsesFlaserWithCarmenBeamAngles) {
  LaserReading r;
  ASSERT_TRUE(ParseLaserLine(FlaserLine(180, 2.5, "976052857.337530"), {}, r).ok());
  ASSERT_EQ(r.scan.beam_count, 180U);
  EXPECT_NEAR(r.scan.angle_rad[0], -std::numbers::pi / 2.0, 1e-6);  // first beam at −90°
  EXPECT_NEAR(r.scan.angle_rad[1] - r.scan.angle_rad[0], std::numbers::pi / 180.0, 1e-6);  // 1°
  EXPECT_NEAR(r.scan.angle_rad[179], std::numbers::pi / 180.0 * 89.0, 1e-5);
  EXPECT_FLOAT_EQ(r.scan.range_m[3], 2.5F);
  EXPECT_EQ(r.scan.first_stamp_ns, 976052857337530000LL);
  EXPECT_DOUBLE_EQ(r.laser_pose.x_m, 1.0);
  EXPECT_DOUBLE_EQ(r.odometry.x_m, 1.1);
  EXPECT_DOUBLE_EQ(r.odometry.yaw_rad, 0.6);

  ASSERT_TRUE(ParseLaserLine(FlaserLine(360, 1.0, "5.0"), {}, r).ok());
  EXPECT_NEAR(r.scan.angle_rad[1] - r.scan.angle_rad[0], std::numbers::pi / 360.0, 1e-6);  // 0.5°
}

TEST(CarmenReader, FarRangesAreNoReturn) {
  LaserReading r;
  ASSERT_TRUE(ParseLaserLine(FlaserLine(4, 81.91, "1.0"), {}, r).ok());
  EXPECT_TRUE(std::isinf(r.scan.range_m[0]));
  ASSERT_TRUE(ParseLaserLine(FlaserLine(4, 0.0, "1.0"), {}, r).ok());
  EXPECT_TRUE(std::isnan(r.scan.range_m[0]));
}

TEST(CarmenReader, StampsParseExactly) {
  EXPECT_EQ(ParseStampNs("976052857.337530").value(), 976052857337530000LL);
  EXPECT_EQ(ParseStampNs("12").value(), 12'000'000'000LL);
  EXPECT_EQ(ParseStampNs("1.0000000019").value(), 1'000'000'001LL);
  EXPECT_FALSE(ParseStampNs("1.2e3").ok());
  EXPECT_FALSE(ParseStampNs("-1.0").ok());
  EXPECT_FALSE(ParseStampNs("").ok());
}

TEST(CarmenReader, ReadsPlainAndGzipAndNamesBadLines) {
  const std::string good = FlaserLine(3, 1.0, "10.0") + "\n" +
                           "ODOM 0 0 0 0.1 0.0 0.0 10.05 host 0\n" +
                           "# comment\nPARAM robot_width 0.5\n" + FlaserLine(3, 1.0, "9.5") + "\n";
  const std::string plain = TempPath("log.clf");
  std::ofstream(plain) << good << FlaserLine(3, 1.0, "11.0").substr(0, 20) << "\n";
  auto reader = CarmenReader::Open(plain);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  LaserReading r;
  ASSERT_TRUE(reader->Next(r).value());
  EXPECT_EQ(r.line, 1U);
  ASSERT_TRUE(reader->Next(r).value());
  EXPECT_EQ(r.line, 5U);
  EXPECT_EQ(reader->stats().stamps_backwards, 1U);  // 9.5 after 10.0: counted, not fatal
  EXPECT_EQ(reader->stats().odometry_lines, 1U);
  auto bad = reader->Next(r);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find(":6:"), std::string::npos) << bad.error().message;
  std::remove(plain.c_str());

  const std::string gz = TempPath("log.clf.gz");
  gzFile f = gzopen(gz.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  gzputs(f, good.c_str());
  gzclose(f);
  auto zipped = CarmenReader::Open(gz);
  ASSERT_TRUE(zipped.ok());
  int readings = 0;
  for (;;) {
    auto next = zipped->Next(r);
    ASSERT_TRUE(next.ok()) << next.error().message;
    if (!next.value()) break;
    ++readings;
  }
  EXPECT_EQ(readings, 2);
  std::remove(gz.c_str());
}

TEST(CarmenReader, RejectsMalformedLinesWithTheProblem) {
  LaserReading r;
  const struct {
    std::string line;
    const char* expect;
  } cases[] = {
      {"FLASER 3 1.0 1.0", "missing field"},
      {"FLASER 3 1.0 x 1.0 0 0 0 0 0 0 1.0 h 0", "not a number"},
      {"FLASER -2 1.0", "num_readings"},
      {"FLASER 99999 1.0", "num_readings"},
      {"FLASER 2 1 1 0 0 0 0 0 0 notastamp h 0", "ipc_timestamp"},
      {"ODOM 1 2 3", "not a laser line"},
  };
  for (const auto& c : cases) {
    const Status s = ParseLaserLine(c.line, {}, r);
    ASSERT_FALSE(s.ok()) << c.line;
    EXPECT_NE(s.error().message.find(c.expect), std::string::npos)
        << c.line << " -> " << s.error().message;
  }
}

TEST(CarmenReader, ParsesRobotLaser1) {
  const std::string line =
      "ROBOTLASER1 0 -1.5707963 3.1415926 0.0174533 80.0 0.01 0 3 1.0 2.0 3.0 0 "
      "0.1 0.2 0.3 1.0 2.0 0.5 0 0 0 0 0 123.5 host 0";
  LaserReading r;
  const Status s = ParseLaserLine(line, {}, r);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(r.scan.beam_count, 3U);
  EXPECT_NEAR(r.scan.angle_rad[2], -1.5707963 + 2 * 0.0174533, 1e-6);
  EXPECT_DOUBLE_EQ(r.odometry.x_m, 1.0);
  EXPECT_DOUBLE_EQ(r.laser_pose.yaw_rad, 0.3);
  EXPECT_EQ(r.scan.first_stamp_ns, 123'500'000'000LL);
}

TEST(CarmenReader, MissingFileIsAnError) {
  auto r = CarmenReader::Open("/nonexistent/log.clf");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/nonexistent/log.clf"), std::string::npos);
}

}  // namespace
}  // namespace doa::carmen
