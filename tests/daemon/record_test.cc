// [record] end to end: the recorder's rotation and disk bound; a lossless replay recorded and
// replayed (doa-slamd --replay FILE.mcap) gives the same trajectory byte for byte, and
// doa-offline's reader gets the folder's scans from the recording; SIGTERM closes the
// recording with its summary, SIGKILL leaves it readable up to its last chunk; a file that is
// not a recording is a clear start-up error.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "common/monotonic_clock.h"
#include "daemon/record/recorder.h"
#include "daemon_harness.h"
#include "mcap/mcap_log_reader.h"
#include "mcap/mcap_reader.h"
#include "mcap/robot_log.h"
#include "replay_fixture.h"
#include "sim/replay_reader.h"
#include "temp_dir.h"

namespace doa::daemon::testing {
namespace {

constexpr auto kRunTimeout = std::chrono::seconds(60);

std::vector<std::string> Recordings(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    if (entry.path().extension() == ".mcap") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

struct Count {
  std::map<std::string, std::uint64_t> by_topic;
  bool complete = false;
  bool truncated = false;
};

Count CountMessages(const std::string& path) {
  Count count;
  auto reader = mcap::McapReader::Open(path);
  EXPECT_TRUE(reader.ok()) << (reader.ok() ? "" : reader.error().message);
  if (!reader.ok()) return count;
  mcap::MessageView message;
  for (;;) {
    Result<bool> next = (*reader)->Next(message);
    EXPECT_TRUE(next.ok()) << path << ": " << (next.ok() ? "" : next.error().message);
    if (!next.ok() || !*next) break;
    ++count.by_topic[message.channel->topic];
  }
  count.complete = (*reader)->complete();
  count.truncated = (*reader)->truncated();
  return count;
}

RunOptions Recorded(const std::string& replay, const std::string& out, bool fast) {
  RunOptions run;
  run.config = SmallTestConfig();
  run.config_from_file = true;
  run.config.record.enabled = true;
  run.config.record.chunk_period_s = 0.2;
  run.config.record.min_free_mb = 0;
  run.replay.folder = replay;
  run.replay.as_fast_as_possible = fast;
  run.out_dir = out;
  run.realtime = false;
  return run;
}

TEST(Recorder, RotatesFilesAndKeepsTheFolderUnderItsBound) {
  TempDir dir;
  RecorderOptions options;
  options.directory = dir.File("rec");
  options.config.enabled = true;
  options.config.compression = "none";
  options.config.chunk_kb = 64;
  options.config.max_file_mb = 1;
  options.config.max_total_mb = 2;
  options.config.min_free_mb = 0;
  options.lossless = true;  // the test thread pushes faster than a lidar: wait, do not drop
  auto recorder = Recorder::Start(options);
  ASSERT_TRUE(recorder.ok()) << recorder.error().message;
  std::mt19937 prng(42);
  std::vector<std::uint8_t> bytes(4096);
  for (int i = 0; i < 1800; ++i) {  // 7.2 MB
    for (std::uint8_t& byte : bytes) byte = static_cast<std::uint8_t>(prng());
    (*recorder)->RecordRead(bytes, 1'000'000'000LL + i * 1'000'000LL);
    can_odom::CanFrame frame;
    frame.id = 0x311;
    frame.dlc = 8;
    frame.stamp_ns = 1'000'000'000LL + i * 1'000'000LL;
    (*recorder)->RecordFrame(frame);
  }
  ASSERT_TRUE((*recorder)->Close().ok());
  const std::string fields = (*recorder)->StatusFields();
  EXPECT_NE(fields.find("record_drops=0"), std::string::npos) << fields;
  EXPECT_NE(fields.find("record_errors=0"), std::string::npos) << fields;
  const std::vector<std::string> files = Recordings(dir.File("rec"));
  std::uint64_t total = 0;
  std::uint64_t reads = 0;
  for (const std::string& file : files) {
    total += std::filesystem::file_size(file);
    Count count = CountMessages(file);
    EXPECT_TRUE(count.complete) << file << " was rotated: it is closed with its summary";
    EXPECT_LE(std::filesystem::file_size(file), (1U << 20) + 70'000U) << file << ": one chunk over";
    reads += count.by_topic["/m10p/raw"];
  }
  EXPECT_GE(files.size(), 2U);
  EXPECT_LE(total, (2U << 20) + (1U << 20)) << "the bound, plus the file being written";
  EXPECT_EQ(fields.find("record_deleted=0 "), std::string::npos) << "old files were deleted";
  EXPECT_GE(std::stoi(fields.substr(fields.find("record_files=") + 13)), 7)
      << "7.2 MB in 1 MB files";
  EXPECT_LT(reads, 1800U) << "the oldest files were deleted";
  EXPECT_GT(reads, 200U);
}

TEST(Recording, ReplayOfARecordingIsTheReplayOfTheFolder) {
  TempDir dir;
  Result<TinyReplay> replay = WriteTinyReplay(dir.File("replay"));
  ASSERT_TRUE(replay.ok()) << replay.error().message;
  const pid_t first = ForkDaemon(Recorded(dir.File("replay"), dir.File("out-a"), true));
  ASSERT_EQ(WaitForExit(first, kRunTimeout), std::optional<int>(0));
  const std::vector<std::string> files = Recordings(dir.File("out-a/recordings"));
  ASSERT_EQ(files.size(), 1U);
  const Count count = CountMessages(files[0]);
  EXPECT_TRUE(count.complete);
  EXPECT_EQ(count.by_topic.at("/m10p/raw"), replay->packets) << "one message per replayed read";
  EXPECT_EQ(count.by_topic.at("/can/frames"), replay->can_frames);
  EXPECT_GT(count.by_topic.at("/pose"), 10U);
  EXPECT_EQ(count.by_topic.at("/pose"), count.by_topic.at("/doa/factor"));

  // The recording through the daemon: the same trajectory, byte for byte.
  RunOptions again = Recorded(files[0], dir.File("out-b"), true);
  again.config.record.enabled = false;
  const pid_t second = ForkDaemon(again);
  ASSERT_EQ(WaitForExit(second, kRunTimeout), std::optional<int>(0));
  const std::string trajectory = ReadText(dir.File("out-a/latest/trajectory.tum"));
  EXPECT_FALSE(trajectory.empty());
  EXPECT_EQ(trajectory, ReadText(dir.File("out-b/latest/trajectory.tum")));

  // doa-offline's reader: the folder's scans and odometry, exactly.
  auto folder = sim::ReplayFolderReader::Open(dir.File("replay"));
  ASSERT_TRUE(folder.ok()) << folder.error().message;
  auto recording = mcap::McapLogReader::Open(files[0]);
  ASSERT_TRUE(recording.ok()) << recording.error().message;
  auto a = std::make_unique<sim::JoinedScan>();
  auto b = std::make_unique<sim::JoinedScan>();
  std::size_t scans = 0;
  for (;;) {
    Result<bool> next_a = (*folder)->Next(*a);
    Result<bool> next_b = (*recording)->Next(*b);
    ASSERT_TRUE(next_a.ok() && next_b.ok());
    ASSERT_EQ(*next_a, *next_b) << "scan " << scans;
    if (!*next_a) break;
    ++scans;
    ASSERT_EQ(a->scan.first_stamp_ns, b->scan.first_stamp_ns);
    ASSERT_EQ(a->scan.beam_count, b->scan.beam_count);
    for (std::uint32_t i = 0; i < a->scan.beam_count; ++i) {
      ASSERT_EQ(std::memcmp(&a->scan.range_m[i], &b->scan.range_m[i], sizeof(float)), 0);
    }
    ASSERT_EQ(a->odometry_pose.x_m, b->odometry_pose.x_m);
    ASSERT_EQ(a->odometry_pose.yaw_rad, b->odometry_pose.yaw_rad);
  }
  EXPECT_GE(scans + 3, replay->revolutions);
  EXPECT_EQ((*recording)->laser_mount().x_m, (*folder)->laser_mount().x_m);
}

TEST(Recording, SigtermClosesItSigkillLeavesItReadable) {
  TempDir dir;
  TinyReplayOptions long_run;
  long_run.duration_s = 8.0;
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), long_run).ok());
  for (const int signal_number : {SIGTERM, SIGKILL}) {
    const std::string out = dir.File(signal_number == SIGTERM ? "term" : "kill");
    const pid_t pid = ForkDaemon(Recorded(dir.File("replay"), out, false));
    ASSERT_TRUE(WaitForSocket(out + "/doa-slamd.sock", std::chrono::seconds(10)));
    SleepUntil(MonotonicNowNs() + 2'500'000'000);
    ::kill(pid, signal_number);
    int signal_seen = 0;
    const std::optional<int> code = WaitForExit(pid, std::chrono::seconds(20), &signal_seen);
    const std::vector<std::string> files = Recordings(out + "/recordings");
    ASSERT_EQ(files.size(), 1U);
    Count count = CountMessages(files[0]);
    EXPECT_GT(count.by_topic["/m10p/raw"], 100U) << "2.5 s of lidar reads";
    EXPECT_GT(count.by_topic["/can/frames"], 100U);
    if (signal_number == SIGTERM) {
      EXPECT_EQ(code, std::optional<int>(0));
      EXPECT_TRUE(count.complete) << "closed with its summary on SIGTERM";
    } else {
      EXPECT_EQ(signal_seen, SIGKILL);
      EXPECT_FALSE(count.complete);
      EXPECT_TRUE(count.truncated) << "read up to its last chunk";
      // And it replays through doa-offline's reader.
      auto reader = mcap::McapLogReader::Open(files[0]);
      ASSERT_TRUE(reader.ok()) << reader.error().message;
      auto scan = std::make_unique<sim::JoinedScan>();
      int scans = 0;
      for (;;) {
        Result<bool> next = (*reader)->Next(*scan);
        ASSERT_TRUE(next.ok()) << next.error().message;
        if (!*next) break;
        ++scans;
      }
      EXPECT_GT(scans, 10);
      EXPECT_FALSE((*reader)->end_note().empty());
    }
  }
}

TEST(Recording, ReplayingSomethingElseIsAClearError) {
  TempDir dir;
  {
    std::ofstream junk(dir.File("junk.mcap"));
    junk << "this is not an MCAP file at all";
  }
  RunOptions run = Recorded(dir.File("junk.mcap"), dir.File("out"), true);
  run.config.record.enabled = false;
  run.config_from_file = false;  // the replay's meta is then read from it: the first error
  const pid_t pid = ForkDaemon(run);
  EXPECT_EQ(WaitForExit(pid, kRunTimeout), std::optional<int>(kExitFailure));
  auto meta = mcap::ReadReplayMeta(dir.File("junk.mcap"));
  ASSERT_FALSE(meta.ok());
  EXPECT_NE(meta.error().message.find("not an MCAP file"), std::string::npos);
}

}  // namespace
}  // namespace doa::daemon::testing
