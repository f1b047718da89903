#include "drivers/m10p/replay_byte_source.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "common/monotonic_clock.h"
#include "drivers/m10p/m10p_decoder.h"
#include "drivers/m10p/m10p_index.h"
#include "m10p_test_stream.h"

namespace doa::m10p {
namespace {

using namespace std::chrono_literals;
using testing::CollectingSink;
using testing::MakeTestStream;
using testing::TestStream;

class ReplayByteSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("m10p_replay_" + std::to_string(::getpid()) + "_" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }

  void WriteFolder(const std::vector<std::uint8_t>& bytes, const std::vector<PacketRecord>& index) {
    std::ofstream(folder_ / "m10p.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    ASSERT_TRUE(WriteM10pIndexFile((folder_ / "m10p.index").string(), index).ok());
  }

  std::filesystem::path folder_;
};

TEST_F(ReplayByteSourceTest, AsFastAsPossibleGivesPacketsWithTheirRecordedStamps) {
  StreamWriterOptions options;
  options.start_ns = 5'000'000'000;
  const TestStream stream = MakeTestStream(options, 24 * 3);
  WriteFolder(stream.bytes, stream.index);
  auto source = ReplayByteSource::OpenFolder(folder_.string());
  ASSERT_TRUE(source.ok()) << source.error().message;
  EXPECT_EQ((*source)->packet_count(), stream.index.size());
  EXPECT_EQ((*source)->first_stamp_ns(), stream.index.front().stamp_ns);

  M10pDecoder decoder;
  CollectingSink sink;
  std::array<std::uint8_t, 4096> buffer{};
  std::size_t packet = 0;
  while (true) {
    auto read = (*source)->Read(buffer, 100ms);
    ASSERT_TRUE(read.ok()) << read.error().message;
    if (read->status == ReadStatus::kEndOfStream) break;
    ASSERT_EQ(read->status, ReadStatus::kData);
    ASSERT_LT(packet, stream.index.size());
    EXPECT_EQ(read->stamp_ns, stream.index[packet].stamp_ns);
    EXPECT_EQ(read->bytes, 20U + 2U * stream.plans[packet].point_count);  // one packet per read
    decoder.Feed(std::span<const std::uint8_t>(buffer.data(), read->bytes), read->stamp_ns, sink);
    ++packet;
  }
  decoder.Flush(sink);
  EXPECT_EQ(packet, stream.index.size());
  ASSERT_EQ(sink.scans.size(), 3U);
  // Stamps decode exactly to the writer's planned sample times.
  EXPECT_EQ(sink.scans[0].first_stamp_ns, stream.plans[0].sample_ns[0]);
  EXPECT_EQ(sink.scans[2].last_stamp_ns,
            stream.plans.back().sample_ns[stream.plans.back().point_count - 1]);
}

TEST_F(ReplayByteSourceTest, SmallBuffersSplitAPacketAndGarbageBeforeTheFirstIsKept) {
  const TestStream stream = MakeTestStream({}, 24 + 1);
  std::vector<std::uint8_t> bytes = {0x00, 0x13, 0xA5};  // line noise before the first packet
  bytes.insert(bytes.end(), stream.bytes.begin(), stream.bytes.end());
  std::vector<PacketRecord> index = stream.index;
  for (PacketRecord& record : index) record.offset_bytes += 3;
  WriteFolder(bytes, index);
  auto source = ReplayByteSource::OpenFolder(folder_.string());
  ASSERT_TRUE(source.ok()) << source.error().message;
  M10pDecoder decoder;
  CollectingSink sink;
  std::array<std::uint8_t, 50> buffer{};
  std::size_t total = 0;
  while (true) {
    auto read = (*source)->Read(buffer, 100ms);
    ASSERT_TRUE(read.ok());
    if (read->status != ReadStatus::kData) break;
    total += read->bytes;
    decoder.Feed(std::span<const std::uint8_t>(buffer.data(), read->bytes), read->stamp_ns, sink);
  }
  EXPECT_EQ(total, bytes.size());
  EXPECT_EQ(sink.scans.size(), 1U);
  EXPECT_EQ(decoder.parser().stats().data_packets, 25U);
  EXPECT_EQ(decoder.parser().stats().discarded_bytes, 3U);
}

TEST_F(ReplayByteSourceTest, RealTimePacingNeverDeliversEarly) {
  const TestStream stream = MakeTestStream({}, 24);  // one revolution: 83 ms
  WriteFolder(stream.bytes, stream.index);
  io::ReplayClock clock;
  clock.pacing = io::Pacing::kRealTime;
  clock.speed = 2.0;
  auto source = ReplayByteSource::OpenFolder(folder_.string(), clock);
  ASSERT_TRUE(source.ok());
  std::array<std::uint8_t, 4096> buffer{};
  std::int64_t start_ns = 0;
  std::size_t packet = 0;
  while (true) {
    auto read = (*source)->Read(buffer, 20ms);
    ASSERT_TRUE(read.ok());
    if (read->status == ReadStatus::kEndOfStream) break;
    if (read->status == ReadStatus::kTimeout) continue;
    const std::int64_t now_ns = MonotonicNowNs();
    if (packet == 0) start_ns = now_ns;
    const std::int64_t due_ns =
        start_ns + (stream.index[packet].stamp_ns - stream.index[0].stamp_ns) / 2;
    EXPECT_GE(now_ns + 1'000'000, due_ns) << "packet " << packet << " delivered early";
    ++packet;
  }
  EXPECT_EQ(packet, 24U);
}

TEST_F(ReplayByteSourceTest, ShutdownInterruptsTheWait) {
  StreamWriterOptions options;
  const TestStream stream = MakeTestStream(options, 2);
  std::vector<PacketRecord> index = stream.index;
  index[1].stamp_ns += 60'000'000'000;  // a minute later
  WriteFolder(stream.bytes, index);
  io::ReplayClock clock;
  clock.pacing = io::Pacing::kRealTime;
  auto source = ReplayByteSource::OpenFolder(folder_.string(), clock);
  ASSERT_TRUE(source.ok());
  std::array<std::uint8_t, 4096> buffer{};
  ASSERT_EQ((*source)->Read(buffer, 1s)->status, ReadStatus::kData);
  std::thread stopper([&] {
    std::this_thread::sleep_for(50ms);
    (*source)->RequestShutdown();
  });
  auto read = (*source)->Read(buffer, 30s);
  stopper.join();
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(read->status, ReadStatus::kShutdown);
}

TEST_F(ReplayByteSourceTest, BadFoldersAreClearErrors) {
  auto missing = ReplayByteSource::OpenFolder((folder_ / "nope").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("m10p.index"), std::string::npos);

  const TestStream stream = MakeTestStream({}, 2);
  std::vector<PacketRecord> index = stream.index;
  index.push_back({stream.bytes.size() + 10, index.back().stamp_ns + 1});
  WriteFolder(stream.bytes, index);
  auto beyond = ReplayByteSource::OpenFolder(folder_.string());
  ASSERT_FALSE(beyond.ok());
  EXPECT_NE(beyond.error().message.find("beyond the end"), std::string::npos)
      << beyond.error().message;
}

}  // namespace
}  // namespace doa::m10p
