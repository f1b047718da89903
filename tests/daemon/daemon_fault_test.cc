// doa-slamd under faults, each in a forked daemon: garbage and silence on the lidar line, a
// stalled and resumed CAN stream, SIGTERM mid-run, SIGKILL in the middle of a map save. The
// daemon must keep running (or exit as documented), lose nothing it has committed, and report
// the truth in its status.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <random>

#include "common/monotonic_clock.h"
#include "daemon/control_protocol.h"
#include "daemon/map_store.h"
#include "daemon_harness.h"
#include "drivers/m10p/fd_byte_source.h"
#include "drivers/m10p/m10p_index.h"
#include "replay_fixture.h"
#include "temp_dir.h"

namespace doa::daemon::testing {
namespace {

constexpr auto kRunTimeout = std::chrono::seconds(60);
constexpr std::int64_t kSecondNs = 1'000'000'000;

std::uint64_t Field(const std::map<std::string, std::string, std::less<>>& fields,
                    const std::string& key) {
  const auto it = fields.find(key);
  return it == fields.end() ? 0 : std::stoull(it->second);
}

struct Slamctl {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

Slamctl RunSlamctl(const std::string& arguments) {
  Slamctl run;
  FILE* pipe = ::popen((std::string(DOA_SLAMCTL_COMMAND) + " " + arguments + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return run;
  char chunk[512];
  std::size_t n = 0;
  while ((n = std::fread(chunk, 1, sizeof chunk, pipe)) > 0) run.output.append(chunk, n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// Every fault runs twice: GMapping (`[doa] source = "off"`) and with the shipped DOA agent
// (`"network"`, nn/models/doa-agent.doaw): the network path must survive the same faults.
class DaemonFaults : public ::testing::TestWithParam<bool> {
 protected:
  static DaemonConfig Config() { return GetParam() ? DoaOnTestConfig() : SmallTestConfig(); }
};

RunOptions RealTimeReplay(const std::string& folder, const std::string& out, bool doa_on) {
  RunOptions run;
  run.config = doa_on ? DoaOnTestConfig() : SmallTestConfig();
  run.config_from_file = true;
  run.config.output.status_log = true;
  run.replay.folder = folder;
  run.out_dir = out;
  run.realtime = false;
  return run;
}

TEST_P(DaemonFaults, GarbageAndSilenceOnTheLidarLine) {
  TempDir dir;
  TinyReplayOptions options;
  options.duration_s = 4.8;
  Result<TinyReplay> replay = WriteTinyReplay(dir.File("replay"), options);
  ASSERT_TRUE(replay.ok());
  Result<m10p::PtyPair> pty = m10p::OpenPtyPair();
  ASSERT_TRUE(pty.ok()) << pty.error().message;
  auto index = m10p::ReadM10pIndexFile(dir.File("replay/m10p.index"));
  ASSERT_TRUE(index.ok());
  const std::string bytes = ReadText(dir.File("replay/m10p.bin"));

  const std::int64_t start_ns = MonotonicNowNs() + 1'500'000'000;
  // One origin for both schedules, the earlier stream's first stamp: the CAN log starts 0.1 s
  // before the lidar, and its first frames must be delivered at their own times too.
  const std::int64_t origin_ns = replay->first_can_stamp_ns;
  RunOptions run;
  run.config = Config();
  run.config_from_file = true;
  run.config.lidar.source = "fd";
  run.config.lidar.device = pty->slave_path;
  run.config.odometry.source = "candump";
  run.config.odometry.candump_path = dir.File("replay/odom.candump");
  run.config.odometry.candump_start_mono_ns = start_ns;
  run.config.odometry.candump_origin_ns = origin_ns;
  run.config.output.status_log = true;
  run.out_dir = dir.File("out");
  run.realtime = false;
  const pid_t pid = ForkDaemon(run, {pty->master_fd});
  const std::string socket = dir.File("out/doa-slamd.sock");
  ASSERT_TRUE(WaitForSocket(socket, std::chrono::seconds(10)));

  std::mt19937 prng(42);
  std::uniform_int_distribution<int> byte(0, 255);
  const auto write_garbage = [&](std::size_t count) {
    std::string garbage(count, '\0');
    for (char& c : garbage) c = static_cast<char>(byte(prng));
    ASSERT_EQ(::write(pty->master_fd, garbage.data(), garbage.size()),
              static_cast<ssize_t>(garbage.size()));
  };
  write_garbage(3000);  // a line full of noise before the first packet
  // Lidar silent for [1.2 s, 3.0 s) of the replay; the CAN log keeps playing. The daemon's view
  // may lag behind the writer's (a sanitizer slows its reader), so its status is polled.
  const std::int64_t lidar_start_ns = start_ns + (replay->first_packet_stamp_ns - origin_ns);
  const std::int64_t silence_begin_ns = lidar_start_ns + 1'200'000'000;
  const std::int64_t silence_end_ns = lidar_start_ns + 3'000'000'000;
  bool garbage_mid_stream = false;
  std::map<std::string, std::string, std::less<>> during;
  std::map<std::string, std::string, std::less<>> after;
  std::string pose_during;
  for (std::size_t i = 0; i < index->size(); ++i) {
    const std::int64_t due_ns = start_ns + ((*index)[i].stamp_ns - origin_ns);
    if (due_ns >= silence_end_ns && during.empty()) {
      for (std::int64_t at = silence_begin_ns + 600'000'000; at < silence_end_ns;
           at += 100'000'000) {
        SleepUntil(at);
        during = QueryStatus(socket);
        if (during["lidar"] == "silent") {
          pose_during = QueryPose(socket);
          break;
        }
      }
    }
    if (due_ns >= silence_begin_ns && due_ns < silence_end_ns) continue;
    if (!garbage_mid_stream && due_ns >= lidar_start_ns + 600'000'000) {
      write_garbage(500);
      garbage_mid_stream = true;
    }
    const std::size_t begin = (*index)[i].offset_bytes;
    const std::size_t end = i + 1 < index->size() ? (*index)[i + 1].offset_bytes : bytes.size();
    SleepUntil(due_ns);
    ASSERT_EQ(::write(pty->master_fd, bytes.data() + begin, end - begin),
              static_cast<ssize_t>(end - begin));
  }
  // Recovered once the bytes came back (polled: the daemon may still be catching up).
  for (int attempt = 0; attempt < 30; ++attempt) {
    after = QueryStatus(socket);
    if (after["lidar"] == "ok" && after["pose_quality"] == "tracking") break;
    SleepUntil(MonotonicNowNs() + 100'000'000);
  }
  SleepUntil(MonotonicNowNs() + 300'000'000);
  ::close(pty->master_fd);
  ASSERT_EQ(WaitForExit(pid, kRunTimeout), std::optional<int>(0));

  // During the silence: flagged, and the pose is dead reckoning from the last scan pose.
  EXPECT_EQ(during["doa"], GetParam() ? "network-fixed" : "off");  // the shipped engine
  EXPECT_EQ(during["lidar"], "silent");
  EXPECT_EQ(during["odometry"], "ok");
  EXPECT_EQ(during["state"], "degraded");
  EXPECT_EQ(during["pose_quality"], "odometry-only");
  EXPECT_NE(pose_during.find("kind=odometry"), std::string::npos) << pose_during;
  EXPECT_NE(pose_during.find("quality=odometry-only"), std::string::npos) << pose_during;
  EXPECT_EQ(after["lidar"], "ok");
  EXPECT_EQ(after["state"], "running");
  EXPECT_EQ(after["pose_quality"], "tracking");
  EXPECT_GT(Field(after, "slam_scans"), Field(during, "slam_scans"));
  // Nothing hidden: the garbage is counted, the scans kept coming after it.
  Result<ReplyLine> last = ParseReplyLine(LastLine(dir.File("out/latest/status.log")));
  ASSERT_TRUE(last.ok());
  EXPECT_GE(Field(last->fields, "lidar_parse_errors"), 2U);
  EXPECT_GE(Field(last->fields, "lidar_discarded_bytes"), 3000U);
  EXPECT_GE(Field(last->fields, "lidar_gaps"), 1U) << "the 1.8 s silence is a packet gap";
  EXPECT_GE(Field(last->fields, "slam_scans"), 20U);
  EXPECT_TRUE(LoadMap(dir.File("out/latest/map.yaml")).ok());
}

TEST_P(DaemonFaults, StalledAndResumedCanStream) {
  TempDir dir;
  TinyReplayOptions options;
  options.duration_s = 4.0;
  options.can_gap_start_s = 1.0;
  options.can_gap_end_s = 2.2;
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), options).ok());
  const pid_t pid = ForkDaemon(RealTimeReplay(dir.File("replay"), dir.File("out"), GetParam()));
  const std::string socket = dir.File("out/doa-slamd.sock");
  ASSERT_TRUE(WaitForSocket(socket, std::chrono::seconds(10)));
  const std::int64_t started_ns = MonotonicNowNs();  // the replay starts within ~50 ms of this

  // Polled through the stall [1.0 s, 2.2 s) and after it: the daemon's view may lag (TSan).
  std::map<std::string, std::string, std::less<>> during;
  for (std::int64_t at = started_ns + 1'300'000'000; at < started_ns + 2'300'000'000;
       at += 100'000'000) {
    SleepUntil(at);
    during = QueryStatus(socket);
    if (during["odometry"] == "silent" && Field(during, "held_scans") >= 1) break;
  }
  std::map<std::string, std::string, std::less<>> after;
  for (std::int64_t at = started_ns + 2'900'000'000; at < started_ns + 3'800'000'000;
       at += 100'000'000) {
    SleepUntil(at);
    after = QueryStatus(socket);
    if (after["odometry"] == "ok" && after["state"] == "running") break;
  }
  ASSERT_EQ(WaitForExit(pid, kRunTimeout), std::optional<int>(0));

  EXPECT_EQ(during["odometry"], "silent");
  EXPECT_EQ(during["lidar"], "ok");
  EXPECT_EQ(during["state"], "degraded");
  EXPECT_EQ(during["pose_quality"], "held");
  EXPECT_GE(Field(during, "held_scans"), 1U) << "scans wait for the odometry";
  EXPECT_EQ(after["odometry"], "ok");
  EXPECT_EQ(after["state"], "running");
  EXPECT_GT(Field(after, "slam_scans"), Field(during, "slam_scans"));

  Result<ReplyLine> last = ParseReplyLine(LastLine(dir.File("out/latest/status.log")));
  ASSERT_TRUE(last.ok());
  // Scans of the stall that waited longer than max_odometry_wait_s are dropped and counted;
  // the rest are interpolated across the gap once the odometry returns.
  const std::uint64_t dropped = Field(last->fields, "dropped_late");
  const std::uint64_t processed = Field(last->fields, "slam_scans");
  EXPECT_GE(dropped, 5U);
  EXPECT_LE(dropped, 14U);  // the stall is 1.2 s = 14.4 revolutions
  EXPECT_EQ(processed + dropped + Field(last->fields, "dropped_too_old") +
                Field(last->fields, "scan_drops"),
            Field(last->fields, "lidar_scans"))
      << "every scan is accounted for";
  const Trajectory trajectory = ReadTrajectory(dir.File("out/latest/trajectory.tum"));
  EXPECT_EQ(trajectory.size(), processed);
}

TEST_P(DaemonFaults, SigtermMidRunSavesAndExitsZero) {
  TempDir dir;
  TinyReplayOptions options;
  options.duration_s = 4.0;
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), options).ok());
  const pid_t pid = ForkDaemon(RealTimeReplay(dir.File("replay"), dir.File("out"), GetParam()));
  const std::string socket = dir.File("out/doa-slamd.sock");
  ASSERT_TRUE(WaitForSocket(socket, std::chrono::seconds(10)));
  SleepUntil(MonotonicNowNs() + 1'000'000'000);
  // doa-slamctl, the binary, against the running daemon.
  const Slamctl pose = RunSlamctl("--socket " + socket + " pose");
  EXPECT_EQ(pose.exit_code, 0) << pose.output;
  EXPECT_EQ(pose.output.rfind("pose kind=", 0), 0U) << pose.output;
  const Slamctl status = RunSlamctl("--socket " + socket + " status");
  EXPECT_EQ(status.exit_code, 0) << status.output;
  EXPECT_NE(status.output.find("\nlidar=ok\n"), std::string::npos) << status.output;
  // save-map writes inside the state directory only (issue 23 item 2).
  const Slamctl saved = RunSlamctl("--socket " + socket + " save-map manual");
  EXPECT_EQ(saved.exit_code, 0) << saved.output;
  EXPECT_EQ(saved.output, "ok saved=" + dir.File("out/manual.yaml") + "\n");
  EXPECT_TRUE(LoadMap(dir.File("out/manual.yaml")).ok());
  const Slamctl again = RunSlamctl("--socket " + socket + " save-map manual-2");
  EXPECT_NE(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("at most one per 5.0 s"), std::string::npos) << again.output;
  EXPECT_FALSE(std::filesystem::exists(dir.File("out/manual-2.yaml")));
  const Slamctl outside = RunSlamctl("--socket " + socket + " save-map " + dir.File("manual"));
  EXPECT_NE(outside.exit_code, 0) << outside.output;
  EXPECT_NE(outside.output.find("outside the state directory"), std::string::npos)
      << outside.output;
  const Slamctl escape = RunSlamctl("--socket " + socket + " save-map ../escaped");
  EXPECT_NE(escape.exit_code, 0) << escape.output;
  EXPECT_FALSE(std::filesystem::exists(dir.File("escaped.yaml")));
  const Slamctl nobody = RunSlamctl("--socket " + dir.File("nobody.sock") + " pose");
  EXPECT_EQ(nobody.exit_code, 1);
  EXPECT_NE(nobody.output.find("is doa-slamd running?"), std::string::npos) << nobody.output;

  SleepUntil(MonotonicNowNs() + 500'000'000);
  const std::uint64_t scans_before = Field(QueryStatus(socket), "slam_scans");
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  const std::int64_t signalled_ns = MonotonicNowNs();
  ASSERT_EQ(WaitForExit(pid, std::chrono::seconds(20)), std::optional<int>(0));
  EXPECT_LT(MonotonicNowNs() - signalled_ns, 5 * kSecondNs) << "[daemon] shutdown bound";

  Result<slam::MapImage> map = LoadMap(dir.File("out/latest/map.yaml"));
  ASSERT_TRUE(map.ok()) << map.error().message;
  const Trajectory trajectory = ReadTrajectory(dir.File("out/latest/trajectory.tum"));
  EXPECT_GE(trajectory.size(), scans_before) << "nothing processed before SIGTERM is lost";
  EXPECT_LT(trajectory.size(), 40U) << "stopped mid-run, not at the end";
  EXPECT_FALSE(std::filesystem::exists(socket)) << "the socket is removed on exit";
}

// Kills the daemon while a map save is between creating its temporary file and renaming it:
// the map committed before must still load, the restart clears the debris and resumes from it.
TEST_P(DaemonFaults, SigkillMidSaveKeepsThePreviousMapAndTheRestartResumes) {
  TempDir dir;
  TinyReplayOptions options;
  options.duration_s = 6.0;
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), options).ok());
  std::filesystem::create_directories(dir.File("out/runs"));
  const int watch = ::inotify_init1(IN_CLOEXEC);
  ASSERT_GE(watch, 0);
  // The run folder does not exist yet: watch its parent, then the folder once it appears.
  ASSERT_GE(::inotify_add_watch(watch, dir.File("out/runs").c_str(), IN_CREATE), 0);

  RunOptions run = RealTimeReplay(dir.File("replay"), dir.File("out"), GetParam());
  run.config.output.map_save_period_s = 0.05;
  const pid_t pid = ForkDaemon(run, {watch});
  bool committed = false;
  bool killed = false;
  alignas(inotify_event) char buffer[4096];
  const std::int64_t deadline_ns = MonotonicNowNs() + 20 * kSecondNs;
  while (!killed && MonotonicNowNs() < deadline_ns) {
    const ssize_t n = ::read(watch, buffer, sizeof buffer);
    ASSERT_GT(n, 0);
    for (ssize_t at = 0; at < n && !killed;) {
      const auto* event = reinterpret_cast<const inotify_event*>(buffer + at);
      const std::string name = event->len > 0 ? event->name : "";
      if ((event->mask & IN_ISDIR) != 0 && name == "000001") {
        ASSERT_GE(::inotify_add_watch(watch, dir.File("out/runs/000001").c_str(),
                                      IN_CREATE | IN_MOVED_TO),
                  0);
      }
      if ((event->mask & IN_MOVED_TO) != 0 && name == "resume.state") committed = true;
      if ((event->mask & IN_CREATE) != 0 && committed && name.find(".tmp.") != std::string::npos) {
        ::kill(pid, SIGKILL);  // a save is in flight: its temp file exists, not yet renamed
        killed = true;
      }
      at += static_cast<ssize_t>(sizeof(inotify_event) + event->len);
    }
  }
  ::close(watch);
  ASSERT_TRUE(killed) << "no save was caught in flight";
  int signal_number = 0;
  EXPECT_EQ(WaitForExit(pid, kRunTimeout, &signal_number), std::nullopt);
  EXPECT_EQ(signal_number, SIGKILL);

  Result<slam::MapImage> previous = LoadMap(dir.File("out/runs/000001/map.yaml"));
  ASSERT_TRUE(previous.ok()) << previous.error().message;
  EXPECT_FALSE(std::filesystem::exists(dir.File("out/runs/000001/clean-stop")));
  const std::string map_before = ReadText(dir.File("out/runs/000001/map.yaml"));

  // The restart: a new run folder, resumed from the killed one, whose files stay untouched.
  const pid_t again = ForkDaemon(RealTimeReplay(dir.File("replay"), dir.File("out"), GetParam()));
  ASSERT_TRUE(WaitForSocket(dir.File("out/doa-slamd.sock"), std::chrono::seconds(10)));
  const auto status = QueryStatus(dir.File("out/doa-slamd.sock"));
  ASSERT_EQ(::kill(again, SIGTERM), 0);
  EXPECT_EQ(WaitForExit(again, kRunTimeout), std::optional<int>(0));
  EXPECT_EQ(status.count("run") ? status.at("run") : "", "000002");
  EXPECT_EQ(status.count("resumed_from") ? status.at("resumed_from") : "", "000001");
  EXPECT_EQ(ReadText(dir.File("out/runs/000001/map.yaml")), map_before)
      << "a later run never overwrites an earlier run's files";
  Result<slam::MapImage> reloaded = LoadMap(dir.File("out/runs/000001/map.yaml"));
  ASSERT_TRUE(reloaded.ok()) << reloaded.error().message;
  EXPECT_EQ(reloaded->pixels, previous->pixels);
  EXPECT_TRUE(std::filesystem::exists(dir.File("out/runs/000002/clean-stop")));
  EXPECT_TRUE(LoadMap(dir.File("out/latest/map.yaml")).ok());
}

INSTANTIATE_TEST_SUITE_P(Doa, DaemonFaults, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& param) {
                           return param.param ? "NetworkOn" : "Off";
                         });

}  // namespace
}  // namespace doa::daemon::testing
