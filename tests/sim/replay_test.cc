// The replay folder decodes through the real drivers into exactly the frames the in-process
// stream produced, its files follow docs/replay-format.md, and a run is byte-reproducible.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "common/tum_trajectory.h"
#include "drivers/can_odom/agilex_frames.h"
#include "drivers/can_odom/candump_log.h"
#include "drivers/m10p/m10p_index.h"
#include "sim/labels_csv.h"
#include "sim/replay_reader.h"
#include "sim/replay_writer.h"
#include "tests/sim/sim_test_util.h"
#include "tools/carmen/carmen_reader.h"

namespace doa::sim {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << f.rdbuf();
  return buffer.str();
}

bool SameBits(const LaserScan& a, const LaserScan& b) {
  return a.beam_count == b.beam_count && a.first_stamp_ns == b.first_stamp_ns &&
         a.last_stamp_ns == b.last_stamp_ns &&
         std::memcmp(a.angle_rad.data(), b.angle_rad.data(), a.beam_count * sizeof(float)) == 0 &&
         std::memcmp(a.range_m.data(), b.range_m.data(), a.beam_count * sizeof(float)) == 0;
}

class ReplayTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new Scenario(
        testing::ShortScenario("eval-office", {{1.2, 6.0}, {2.5, 6.0}, {2.5, 5.0}}, 0.3));
    scenario_->lidar.packet_phase_deg = 7.3;  // one packet per revolution straddles 0°
    scenario_->odometry.initial_right_mm = -2147482000;
    dir_ =
        new std::string(::testing::TempDir() + "doa_sim_replay_test_" + std::to_string(::getpid()));
    fs::remove_all(*dir_);
    auto sim = Simulator::Create(*scenario_);
    ASSERT_TRUE(sim.ok());
    auto summary = WriteReplayFolder(**sim, *dir_ + "/a");
    ASSERT_TRUE(summary.ok()) << summary.error().message;
    summary_ = new ReplaySummary(*summary);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete scenario_;
    delete summary_;
  }

  static Scenario* scenario_;
  static std::string* dir_;
  static ReplaySummary* summary_;
};

Scenario* ReplayTest::scenario_ = nullptr;
std::string* ReplayTest::dir_ = nullptr;
ReplaySummary* ReplayTest::summary_ = nullptr;

TEST_F(ReplayTest, FolderDecodesThroughTheDriversIntoTheSimulatedFrames) {
  auto reader = ReplayFolderReader::Open(*dir_ + "/a");
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  auto sim = Simulator::Create(*scenario_);
  ASSERT_TRUE(sim.ok());
  auto frame = std::make_unique<SimFrame>();
  auto joined = std::make_unique<JoinedScan>();
  std::uint64_t frames = 0;
  while ((*sim)->Next(*frame)) {
    auto next = (*reader)->Next(*joined);
    ASSERT_TRUE(next.ok()) << next.error().message;
    ASSERT_TRUE(*next) << "the folder ended after " << frames << " scans";
    ASSERT_TRUE(SameBits(frame->scan, joined->scan)) << "scan " << frames;
    ASSERT_EQ(frame->odometry_pose, joined->odometry_pose) << "scan " << frames;
    ++frames;
  }
  auto end = (*reader)->Next(*joined);
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(*end);
  EXPECT_EQ(frames, summary_->scans);
  EXPECT_GT(frames, 50U);
  const ReplayReaderStats stats = (*reader)->stats();
  EXPECT_EQ(stats.packets_fed, summary_->lidar_packets);
  EXPECT_EQ(stats.can_frames_fed, summary_->can_frames);
  EXPECT_EQ(stats.odometry.rejected_jumps, 0U);
}

TEST_F(ReplayTest, FilesFollowTheReplayFormat) {
  const std::string d = *dir_ + "/a";
  // m10p.index: offsets strictly increase from 0 and cover m10p.bin; stamps never decrease.
  auto index = m10p::ReadM10pIndexFile(d + "/m10p.index");
  ASSERT_TRUE(index.ok()) << index.error().message;
  ASSERT_EQ(index->size(), summary_->lidar_packets);
  EXPECT_EQ(index->front().offset_bytes, 0U);
  EXPECT_EQ(fs::file_size(d + "/m10p.bin"), summary_->lidar_bytes);
  const std::string bin = ReadAll(d + "/m10p.bin");
  for (const m10p::PacketRecord& r : *index) {
    ASSERT_EQ(static_cast<std::uint8_t>(bin[r.offset_bytes]), 0xA5);
    ASSERT_EQ(static_cast<std::uint8_t>(bin[r.offset_bytes + 1]), 0x5A);
  }
  // 288 packets/s.
  const double span_s =
      static_cast<double>(index->back().stamp_ns - index->front().stamp_ns) * 1e-9;
  EXPECT_NEAR(static_cast<double>(index->size()) / span_s, 288.0, 1.0);

  // odom.candump: 0x311 and 0x221 at 50 Hz, 0x211 at 10 Hz, stamps non-decreasing.
  auto log = can_odom::ReadCandumpFile(d + "/odom.candump");
  ASSERT_TRUE(log.ok()) << log.error().message;
  ASSERT_EQ(log->frames.size(), summary_->can_frames);
  int n311 = 0, n221 = 0, n211 = 0;
  for (std::size_t i = 0; i < log->frames.size(); ++i) {
    const can_odom::CanFrame& f = log->frames[i];
    if (i > 0) {
      ASSERT_GE(f.stamp_ns, log->frames[i - 1].stamp_ns);
    }
    n311 += f.id == can_odom::agilex::kOdometryId;
    n221 += f.id == can_odom::agilex::kMotionStateId;
    n211 += f.id == can_odom::agilex::kSystemStateId;
  }
  const double can_span_s =
      static_cast<double>(log->frames.back().stamp_ns - log->frames.front().stamp_ns) * 1e-9;
  EXPECT_NEAR(n311 / can_span_s, 50.0, 0.5);
  EXPECT_EQ(n311, n221);
  EXPECT_NEAR(n211 / can_span_s, 10.0, 0.5);

  // gt.tum at ≥ 100 Hz on the same clock.
  auto gt = ReadTumFile(d + "/gt.tum");
  ASSERT_TRUE(gt.ok()) << gt.error().message;
  ASSERT_EQ(gt->size(), summary_->ground_truth_samples);
  EXPECT_GE(static_cast<double>(gt->size()) / (gt->back().stamp_s - gt->front().stamp_s), 99.9);
  EXPECT_NEAR(gt->front().pose.x_m, 1.2, 1e-9);

  // labels.csv: one row per scan (doa-offline hands these rows to the oracle).
  auto labels = ReadLabelsCsv(d + "/labels.csv");
  ASSERT_TRUE(labels.ok()) << labels.error().message;
  EXPECT_EQ(labels->size(), summary_->scans);

  // log.clf: one ROBOTLASER1 per scan with the scan's odometry, readable by the CARMEN reader.
  auto clf = carmen::CarmenReader::Open(d + "/log.clf");
  ASSERT_TRUE(clf.ok()) << clf.error().message;
  auto reader = ReplayFolderReader::Open(d);
  ASSERT_TRUE(reader.ok());
  auto reading = std::make_unique<carmen::LaserReading>();
  auto joined = std::make_unique<JoinedScan>();
  std::uint64_t readings = 0;
  for (;;) {
    auto next = clf->Next(*reading);
    ASSERT_TRUE(next.ok()) << next.error().message;
    if (!*next) break;
    auto scan = (*reader)->Next(*joined);
    ASSERT_TRUE(scan.ok() && *scan);
    ASSERT_EQ(reading->scan.beam_count, static_cast<std::uint32_t>(kCarmenBeams));
    EXPECT_NEAR(reading->odometry.x_m, joined->odometry_pose.x_m, 1e-6);
    EXPECT_NEAR(reading->odometry.yaw_rad, joined->odometry_pose.yaw_rad, 1e-6);
    EXPECT_NEAR(static_cast<double>(reading->scan.first_stamp_ns - joined->scan.first_stamp_ns),
                0.0, 1e3);
    ++readings;
  }
  EXPECT_EQ(readings, summary_->scans);
  EXPECT_GE(clf->stats().odometry_lines, static_cast<std::size_t>(n311 - 1));

  // meta.txt: what a reader needs.
  auto meta = ReplayMeta::Read(d + "/meta.txt");
  ASSERT_TRUE(meta.ok());
  EXPECT_EQ(meta->Get("scenario"), "eval-office");
  EXPECT_EQ(meta->Get("seed"), std::to_string(scenario_->seed));
  EXPECT_EQ(meta->Get("scans"), std::to_string(summary_->scans));
  EXPECT_EQ(meta->Get("m10p_clockwise"), "true");
  EXPECT_TRUE(meta->Has("time_origin_ns"));
  EXPECT_TRUE(meta->Has("lidar_mount_x_m"));
}

TEST_F(ReplayTest, SameScenarioAndSeedGiveByteIdenticalFolders) {
  auto sim = Simulator::Create(*scenario_);
  ASSERT_TRUE(sim.ok());
  ASSERT_TRUE(WriteReplayFolder(**sim, *dir_ + "/b").ok());
  for (const char* name :
       {"m10p.bin", "m10p.index", "odom.candump", "gt.tum", "labels.csv", "log.clf", "meta.txt"}) {
    EXPECT_TRUE(ReadAll(*dir_ + "/a/" + name) == ReadAll(*dir_ + "/b/" + name)) << name;
  }
  // Another seed changes the noise, hence the bytes.
  auto other = Simulator::Create(*scenario_, scenario_->seed + 1);
  ASSERT_TRUE(other.ok());
  ASSERT_TRUE(WriteReplayFolder(**other, *dir_ + "/c").ok());
  EXPECT_FALSE(ReadAll(*dir_ + "/a/m10p.bin") == ReadAll(*dir_ + "/c/m10p.bin"));
}

TEST(ReplayReaderTest, ReportsMissingAndMalformedFiles) {
  const std::string dir = ::testing::TempDir() + "doa_sim_bad_replay_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto missing = ReplayFolderReader::Open(dir);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("not a replay folder"), std::string::npos);
  std::ofstream(dir + "/meta.txt") << "m10p_clockwise=sideways\n";
  auto bad_meta = ReplayFolderReader::Open(dir);
  ASSERT_FALSE(bad_meta.ok());
  EXPECT_NE(bad_meta.error().message.find("m10p_clockwise"), std::string::npos);
  std::ofstream(dir + "/meta.txt") << "m10p_clockwise=true\n";
  std::ofstream(dir + "/m10p.index") << "# offset_bytes stamp_ns\n0 100\nten 200\n";
  auto bad_index = ReplayFolderReader::Open(dir);
  ASSERT_FALSE(bad_index.ok());
  EXPECT_NE(bad_index.error().message.find(":3"), std::string::npos) << bad_index.error().message;
  fs::remove_all(dir);
}

TEST(LabelsCsvTest, ParsesExactlyAndRejectsWithLineNumbers) {
  auto rows = ParseLabelsCsv(
      "stamp_s,degenerate,eigen_ratio\n1700000000.100531230,1,0.000000\n"
      "1700000000.2,0,0.5\n",
      "l.csv");
  ASSERT_TRUE(rows.ok()) << rows.error().message;
  ASSERT_EQ(rows->size(), 2U);
  EXPECT_EQ((*rows)[0].stamp_ns, 1700000000100531230LL);
  EXPECT_TRUE((*rows)[0].degenerate);
  EXPECT_EQ((*rows)[1].stamp_ns, 1700000000200000000LL);
  EXPECT_EQ(FormatLabelsCsvRow((*rows)[0]), "1700000000.100531230,1,0.000000");
  for (const auto& [text, expected] :
       {std::pair{"stamp_s,degenerate,eigen_ratio\n1.0,2,0.1\n", "l.csv:2: degenerate must be"},
        std::pair{"1.0,1\n", "l.csv:1: expected"}, std::pair{"x,1,0.1\n", "not a time"},
        std::pair{"2.0,1,0.1\n1.0,0,0.1\n", "l.csv:2: stamp goes backwards"},
        std::pair{"1.0,1,abc\n", "eigen_ratio is not a number"}}) {
    auto bad = ParseLabelsCsv(text, "l.csv");
    ASSERT_FALSE(bad.ok()) << text;
    EXPECT_NE(bad.error().message.find(expected), std::string::npos) << bad.error().message;
  }
}

}  // namespace
}  // namespace doa::sim
