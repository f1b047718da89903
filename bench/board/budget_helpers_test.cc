// The instruction-budget tool's pieces that do not depend on the clock: the summary statistics,
// the replay loader's errors, one parser sample per revolution, and the inference rows built
// from seeded random weights (calibrated, so the fixed-point engine can be built).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "bench/board/call_stats.h"
#include "bench/board/inference_budget.h"
#include "bench/board/parser_budget.h"
#include "bench/board/replay_input.h"
#include "drivers/m10p/m10p_decoder.h"
#include "drivers/m10p/m10p_stream_writer.h"
#include "nn/engine/normalize.h"

namespace doa::board {
namespace {

TEST(CallStatsTest, SummarizesMinLowerMedianMaxAndJitter) {
  CallStats stats(8);
  for (const std::int64_t cost : {50, 10, 90, 30}) stats.Add(cost);
  const CallSummary s = stats.Summarize();
  EXPECT_EQ(s.calls, 4U);
  EXPECT_EQ(s.min, 10);
  EXPECT_EQ(s.median, 30);  // lower median of an even count: a measured value
  EXPECT_EQ(s.max, 90);
  EXPECT_DOUBLE_EQ(s.max_over_median, 3.0);
}

TEST(CallStatsTest, NeverGrowsPastItsReservedCapacity) {
  CallStats stats(3);
  for (int i = 0; i < 10; ++i) stats.Add(i);
  EXPECT_EQ(stats.size(), 3U);
  EXPECT_EQ(stats.Summarize().max, 2);
  EXPECT_EQ(CallStats(4).Summarize().calls, 0U);
}

class ReplayFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() /
        ("doa_board_budget_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // `revolutions` full M10P revolutions written by the drivers' encoder, with their index.
  void WriteStream(std::size_t revolutions) {
    m10p::M10pStreamWriter writer(m10p::StreamWriterOptions{});
    std::vector<std::uint8_t> bytes;
    std::vector<m10p::PacketRecord> index;
    std::mt19937 prng(42);
    std::uniform_real_distribution<double> range_m(0.5, 12.0);
    for (std::size_t p = 0; p < 24 * revolutions; ++p) {
      std::vector<double> ranges(writer.plan().point_count);
      for (double& r : ranges) r = range_m(prng);
      index.push_back(writer.AppendPacket(ranges, bytes));
    }
    std::ofstream(dir_ / "m10p.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    std::ofstream text(dir_ / "m10p.index");
    text << "# offset_bytes stamp_ns\n";
    for (const m10p::PacketRecord& r : index) text << r.offset_bytes << ' ' << r.stamp_ns << '\n';
  }

  std::filesystem::path dir_;
};

TEST_F(ReplayFolderTest, MissingOrInconsistentFilesAreErrorsNamingTheFile) {
  auto missing = LoadReplayLidar(dir_.string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("m10p.bin"), std::string::npos) << missing.error().message;

  std::ofstream(dir_ / "m10p.bin") << "0123456789";
  std::ofstream(dir_ / "m10p.index") << "# offset_bytes stamp_ns\n0 100\n40 200\n";
  auto beyond = LoadReplayLidar(dir_.string());
  ASSERT_FALSE(beyond.ok());
  EXPECT_NE(beyond.error().message.find("beyond m10p.bin"), std::string::npos)
      << beyond.error().message;
}

class CountingSink final : public m10p::ScanSink {
 public:
  void OnScan(const LaserScan&) override { ++scans; }
  std::size_t scans = 0;
};

TEST_F(ReplayFolderTest, ParserRowHasOneSamplePerRevolutionAfterTheFirst) {
  WriteStream(6);
  auto lidar = LoadReplayLidar(dir_.string());
  ASSERT_TRUE(lidar.ok()) << lidar.error().message;
  ASSERT_EQ(lidar->packets.size(), 24U * 6U);

  // What the decoder delivers when fed packet by packet, without a final flush.
  m10p::M10pDecoder decoder;
  CountingSink sink;
  for (std::size_t i = 0; i < lidar->packets.size(); ++i) {
    const std::size_t end =
        i + 1 < lidar->packets.size() ? lidar->packets[i + 1].offset_bytes : lidar->bytes.size();
    decoder.Feed(std::span<const std::uint8_t>(lidar->bytes)
                     .subspan(lidar->packets[i].offset_bytes, end - lidar->packets[i].offset_bytes),
                 lidar->packets[i].stamp_ns, sink);
  }
  ASSERT_GE(sink.scans, 3U);

  const BudgetRow row = MeasureParserPerRevolution(*lidar, 0);
  EXPECT_EQ(row.cost.calls, sink.scans - 1);  // the start-up revolution is left out
  EXPECT_LE(row.cost.min, row.cost.median);
  EXPECT_LE(row.cost.median, row.cost.max);
  EXPECT_NE(row.note.find("144 packets"), std::string::npos) << row.note;
}

TEST(InferenceBudgetTest, BothEnginesFromSeededRandomWeights) {
  std::mt19937 prng(42);
  const std::vector<nn::TokenPair> inputs =
      MakeInferenceInputs(12, nn::kDefaultInputScalePerM, prng);
  ASSERT_EQ(inputs.size(), 12U);
  // Consecutive pairs share a token, as consecutive filter updates do.
  EXPECT_EQ(inputs[1].previous.values, inputs[0].current.values);
  for (const float v : inputs[3].current.values) ASSERT_TRUE(std::isfinite(v));

  const auto weights = MakeRandomWeights(inputs, prng);
  ASSERT_TRUE(nn::IsCalibrated(weights->metadata));
  std::string error;
  const std::vector<BudgetRow> rows = MeasureInference(*weights, inputs, 0, &error);
  ASSERT_TRUE(error.empty()) << error;
  ASSERT_EQ(rows.size(), 5U);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].cost.calls, inputs.size()) << rows[i].what;
    EXPECT_EQ(rows[i].target, i < 4 ? 1'000'000 : 0) << rows[i].what;
  }
}

}  // namespace
}  // namespace doa::board
