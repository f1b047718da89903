#include "common/tum_trajectory.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace doa {
namespace {

TEST(TumTrajectoryTest, WriteReadRoundTrip) {
  const Trajectory written = {{1.5, {1.0, -2.0, 0.5}}, {2.25, {3.0, 4.0, -3.0}}};
  const std::string path =
      (std::filesystem::temp_directory_path() / "doa_tum_roundtrip.tum").string();
  ASSERT_TRUE(WriteTumFile(path, written).ok());
  const Result<Trajectory> read = ReadTumFile(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->size(), 2U);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR((*read)[i].stamp_s, written[i].stamp_s, 1e-6);
    EXPECT_NEAR((*read)[i].pose.x_m, written[i].pose.x_m, 1e-8);
    EXPECT_NEAR((*read)[i].pose.y_m, written[i].pose.y_m, 1e-8);
    EXPECT_NEAR((*read)[i].pose.yaw_rad, written[i].pose.yaw_rad, 1e-8);
  }
  std::filesystem::remove(path);
}

TEST(TumTrajectoryTest, MalformedLineNamesTheLine) {
  const Result<Trajectory> read = ParseTum("# header\n1 2 3 0 0 0 0 1\n1 2 x\n", "t.tum");
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.error().message.find("t.tum:3"), std::string::npos) << read.error().message;
}

TEST(TumTrajectoryTest, RejectsNonUnitQuaternion) {
  const Result<Trajectory> read = ParseTum("1 2 3 0 0 0 0 2\n", "q.tum");
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.error().message.find("unit"), std::string::npos);
}

// Found by tests/fuzz/tum_reader_fuzz: a 4e124 s stamp was accepted and written back as a line
// that no longer parsed.
TEST(TumTrajectoryTest, RejectsStampsAndPositionsNoTrajectoryHas) {
  const Result<Trajectory> read = ParseTum("4e124 0.1 0.2 0 0 0 0 1\n", "big.tum");
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.error().message.find("out of range"), std::string::npos);
  EXPECT_FALSE(ParseTum("1 3e9 0 0 0 0 0 1\n", "far.tum").ok());
  EXPECT_TRUE(ParseTum("1700000000.5 -12.5 3 0 0 0 0 1\n", "ok.tum").ok());
}

}  // namespace
}  // namespace doa
