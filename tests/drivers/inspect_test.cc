#include "tools/inspect/inspect.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/source_paths.h"
#include "drivers/m10p/m10p_index.h"

namespace doa::inspect {
namespace {

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

std::string LastLine(const std::string& text) {
  const std::size_t end = text.find_last_not_of('\n');
  const std::size_t begin = text.rfind('\n', end);
  return text.substr(begin == std::string::npos ? 0 : begin + 1, end - begin);
}

class InspectTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("inspect_" + std::to_string(::getpid()) + "_" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    ASSERT_TRUE(WriteSample(folder_.string()).ok());
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::filesystem::path folder_;
};

TEST_F(InspectTest, CommittedSamplesAreWhatTheGeneratorWrites) {
  const std::filesystem::path committed =
      std::filesystem::path(doa::SourceDirectory()) / "tools/inspect/samples";
  if (!std::filesystem::exists(committed / "m10p.bin")) {
    GTEST_SKIP() << "source tree samples not found at " << committed;
  }
  for (const char* name : {"m10p.bin", "m10p.index", "odom.candump"}) {
    EXPECT_EQ(ReadFile(committed / name), ReadFile(folder_ / name))
        << name << " differs: regenerate with `doa-inspect make-sample tools/inspect/samples`";
  }
}

TEST_F(InspectTest, M10pSummaryLine) {
  std::ostringstream out;
  const auto summary = InspectM10p((folder_ / "m10p.bin").string(), {}, out);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_EQ(LastLine(out.str() + FormatM10pSummary(*summary)),
            "scans=2 points=3334 valid_points=3228 resyncs=0 bad_length=0 bad_tail=0");
  EXPECT_NE(out.str().find("scan 1 beams=1667"), std::string::npos) << out.str();
}

TEST_F(InspectTest, M10pCountsCorruption) {
  // Garbage in front and a cut-off packet in the middle of a copy without its index.
  std::string bytes = ReadFile(folder_ / "m10p.bin");
  const std::string packet0 = bytes.substr(0, 158);
  const auto index = m10p::ReadM10pIndexFile((folder_ / "m10p.index").string());
  ASSERT_TRUE(index.ok());
  bytes.insert((*index)[12].offset_bytes, packet0.substr(0, 100));  // truncated: bad tail
  bytes.insert(0, std::string("\xA5\x5A\x7F\x00junk", 8));          // bad length
  const auto path = folder_ / "corrupt.bin";
  std::ofstream(path, std::ios::binary) << bytes;
  std::ostringstream out;
  M10pInspectOptions options;
  options.per_scan_lines = false;
  const auto summary = InspectM10p(path.string(), options, out);
  ASSERT_TRUE(summary.ok());
  EXPECT_EQ(summary->scans, 2U);
  EXPECT_EQ(summary->points, 3334U);
  EXPECT_EQ(summary->bad_length, 1U);
  EXPECT_GE(summary->bad_tail, 1U);
  EXPECT_GE(summary->resyncs, 2U);
}

TEST_F(InspectTest, CandumpSummaryLine) {
  std::ostringstream out;
  const auto summary = InspectCandump((folder_ / "odom.candump").string(), {}, out);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_EQ(FormatCandumpSummary(*summary),
            "frames=334 odom_frames=151 unknown=1 final_x_m=0.300000 final_y_m=0.000000 "
            "final_yaw_rad=1.572000");
  EXPECT_NE(out.str().find("0x500 unknown id"), std::string::npos);
}

TEST_F(InspectTest, MissingFilesAreErrors) {
  std::ostringstream out;
  EXPECT_FALSE(InspectM10p((folder_ / "nope.bin").string(), {}, out).ok());
  EXPECT_FALSE(InspectCandump((folder_ / "nope.candump").string(), {}, out).ok());
}

}  // namespace
}  // namespace doa::inspect
