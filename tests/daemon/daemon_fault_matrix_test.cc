// The native rows of the fault matrix (docs/daemon/testing.md "Fault matrix"): clients that never
// read or flood commands, odometer faults, CAN bursts at bus speed, a disk that fills during saves,
// SIGTERM under load. Each forks the daemon on a tiny replay and prints one "fault-matrix:" line
// (what happened, what was lost, how long until the pose was good again) that the README quotes.
// The kernel's rows (USB lidar unplugged, CAN link down, clock step) run on the emulated board.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "common/monotonic_clock.h"
#include "daemon/control_client.h"
#include "daemon/control_protocol.h"
#include "daemon/map_store.h"
#include "daemon_harness.h"
#include "replay_fixture.h"
#include "temp_dir.h"

namespace doa::daemon::testing {
namespace {

constexpr auto kRunTimeout = std::chrono::seconds(120);
using Fields = std::map<std::string, std::string, std::less<>>;

std::uint64_t Field(const Fields& fields, const std::string& key) {
  const auto it = fields.find(key);
  return it == fields.end() ? 0 : std::stoull(it->second);
}

RunOptions Replay(const std::string& folder, const std::string& out, bool lossless) {
  RunOptions run;
  run.config = SmallTestConfig();
  run.config_from_file = true;
  run.config.output.status_log = true;
  run.replay.folder = folder;
  run.replay.as_fast_as_possible = lossless;
  run.out_dir = out;
  run.realtime = false;
  return run;
}

// Resident set of a process, MB.
double RssMb(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (status >> key) {
    if (key == "VmRSS:") {
      double kb = 0;
      status >> kb;
      return kb / 1024.0;
    }
  }
  return -1.0;
}

int ConnectRaw(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::snprintf(address.sun_path, sizeof address.sun_path, "%s", path.c_str());
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

struct Difference {
  std::size_t compared = 0;
  double max_m = 0.0;
};
Difference Compare(const Trajectory& tested, const Trajectory& reference) {
  Difference d;
  for (const StampedPose& t : tested) {
    for (const StampedPose& r : reference) {
      if (std::abs(r.stamp_s - t.stamp_s) > 1e-6) continue;
      d.max_m = std::max(d.max_m, std::hypot(t.pose.x_m - r.pose.x_m, t.pose.y_m - r.pose.y_m));
      ++d.compared;
      break;
    }
  }
  return d;
}

// Under an emulator (DOA_TEST_EMULATED, set for the cross-built tests run by qemu-aarch64) the
// filter cannot keep real time, so "no scan lost" measures the emulator: reported, not checked.
bool Emulated() { return std::getenv("DOA_TEST_EMULATED") != nullptr; }

Trajectory LosslessReference(const TempDir& dir, const TinyReplayOptions& options) {
  TinyReplayOptions clean;
  clean.duration_s = options.duration_s;
  EXPECT_TRUE(WriteTinyReplay(dir.File("clean"), clean).ok());
  EXPECT_EQ(
      WaitForExit(ForkDaemon(Replay(dir.File("clean"), dir.File("clean-out"), true)), kRunTimeout),
      std::optional<int>(0));
  return ReadTrajectory(dir.File("clean-out/latest/trajectory.tum"));
}

// Issue 23 item 2, from outside: `status` and `pose` sent on and on without reading grew the
// daemon by a gigabyte in 15 s. Now the client is disconnected; a stalled subscriber loses
// stream lines (counted); the daemon, the other clients and the filter carry on.
TEST(FaultMatrix, ClientsThatNeverReadCannotGrowTheDaemon) {
  TempDir dir;
  TinyReplayOptions options;
  options.duration_s = 6.0;
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), options).ok());
  const pid_t pid = ForkDaemon(Replay(dir.File("replay"), dir.File("out"), false));
  const std::string socket = dir.File("out/doa-slamd.sock");
  ASSERT_TRUE(WaitForSocket(socket, std::chrono::seconds(10)));
  const double rss_before = RssMb(pid);
  const int subscriber = ConnectRaw(socket);
  ASSERT_GE(subscriber, 0);
  ASSERT_EQ(::send(subscriber, "subscribe\n", 10, MSG_NOSIGNAL), 10);
  const int flooder = ConnectRaw(socket);
  ASSERT_GE(flooder, 0);
  std::string burst;
  for (int i = 0; i < 512; ++i) burst += "status\npose\n";
  std::size_t sent = 0;
  bool closed = false;
  double max_reply_ms = 0.0;
  const std::int64_t end_ns = MonotonicNowNs() + 3'000'000'000;
  std::int64_t next_probe_ns = 0;
  while (MonotonicNowNs() < end_ns) {
    pollfd p{flooder, POLLOUT, 0};
    if (!closed && ::poll(&p, 1, 5) > 0) {
      const ssize_t n = ::send(flooder, burst.data(), burst.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n > 0) sent += static_cast<std::size_t>(n);
      if (n < 0 && errno != EAGAIN && errno != EINTR) closed = true;
      if ((p.revents & (POLLHUP | POLLERR)) != 0) closed = true;
    }
    if (MonotonicNowNs() >= next_probe_ns) {  // a well-behaved client meanwhile
      const std::int64_t start = MonotonicNowNs();
      ASSERT_FALSE(QueryPose(socket).empty());
      max_reply_ms = std::max(max_reply_ms, static_cast<double>(MonotonicNowNs() - start) * 1e-6);
      next_probe_ns = MonotonicNowNs() + 100'000'000;
    }
  }
  const double rss_after = RssMb(pid);
  const Fields status = QueryStatus(socket);
  ::close(subscriber);
  ::close(flooder);
  ASSERT_EQ(WaitForExit(pid, kRunTimeout), std::optional<int>(0));
  const std::string last = LastLine(dir.File("out/latest/status.log"));
  Result<ReplyLine> final_status = ParseReplyLine(last);
  ASSERT_TRUE(final_status.ok());
  std::printf(
      "fault-matrix: client never reads | flooder sent %.1f MB of commands, disconnected "
      "(clients_closed_slow=%llu); subscriber lost %llu stream lines | RSS %.1f -> %.1f MB | "
      "other client's pose reply max %.1f ms | lost: nothing saved, %llu of %llu scans "
      "processed\n",
      static_cast<double>(sent) / 1e6,
      static_cast<unsigned long long>(Field(status, "clients_closed_slow")),
      static_cast<unsigned long long>(Field(final_status->fields, "stream_lines_dropped")),
      rss_before, rss_after, max_reply_ms,
      static_cast<unsigned long long>(Field(final_status->fields, "slam_scans")),
      static_cast<unsigned long long>(Field(final_status->fields, "lidar_scans")));
  EXPECT_GE(Field(status, "clients_closed_slow"), 1U);
  EXPECT_LT(rss_after - rss_before, 40.0) << "the daemon's memory stays bounded";
  EXPECT_LT(max_reply_ms, 1000.0);
  EXPECT_EQ(Field(final_status->fields, "slam_scans") +
                Field(final_status->fields, "dropped_late") +
                Field(final_status->fields, "dropped_too_old") +
                Field(final_status->fields, "scan_drops"),
            Field(final_status->fields, "lidar_scans"));
}

// A client that sends commands as fast as it can and reads every reply: it is served in turn
// (commands_per_poll), the other clients wait no longer than a round, no scan is lost.
TEST(FaultMatrix, AClientFloodingCommandsDoesNotStarveTheOthers) {
  TempDir dir;
  TinyReplayOptions options;
  options.duration_s = 5.0;
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), options).ok());
  const pid_t pid = ForkDaemon(Replay(dir.File("replay"), dir.File("out"), false));
  const std::string socket = dir.File("out/doa-slamd.sock");
  ASSERT_TRUE(WaitForSocket(socket, std::chrono::seconds(10)));
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> replies{0};
  std::thread flood([&] {
    Result<ControlClient> client = ControlClient::Connect(socket);
    if (!client.ok()) return;
    while (!stop.load()) {
      if (!client->Send("status\nstatus\nstatus\nstatus").ok()) return;
      for (int i = 0; i < 4; ++i) {
        if (!client->ReadLine(5000).ok()) return;
        replies.fetch_add(1);
      }
    }
  });
  double max_reply_ms = 0.0;
  for (int i = 0; i < 25; ++i) {
    const std::int64_t start = MonotonicNowNs();
    ASSERT_EQ(QueryPose(socket).rfind("pose ", 0), 0U);
    max_reply_ms = std::max(max_reply_ms, static_cast<double>(MonotonicNowNs() - start) * 1e-6);
    SleepUntil(MonotonicNowNs() + 100'000'000);
  }
  stop.store(true);
  flood.join();
  ASSERT_EQ(WaitForExit(pid, kRunTimeout), std::optional<int>(0));
  Result<ReplyLine> last = ParseReplyLine(LastLine(dir.File("out/latest/status.log")));
  ASSERT_TRUE(last.ok());
  std::printf(
      "fault-matrix: client flooding commands | %llu replies in %.1f s to the flooder; another "
      "client's pose reply max %.1f ms | lost: nothing, scan_drops=%llu dropped_late=%llu\n",
      static_cast<unsigned long long>(replies.load()), 2.5, max_reply_ms,
      static_cast<unsigned long long>(Field(last->fields, "scan_drops")),
      static_cast<unsigned long long>(Field(last->fields, "dropped_late")));
  EXPECT_GT(replies.load(), Emulated() ? 200U : 1000U);
  EXPECT_LT(max_reply_ms, 500.0);
  if (!Emulated()) {
    EXPECT_EQ(Field(last->fields, "scan_drops"), 0U);
  }
}

// Odometer faults: one corrupt frame (100 m in 20 ms) and the counters restarting from zero.
// The glitch is rejected, the restart re-baselined: the trajectory stays that of a clean drive.
TEST(FaultMatrix, OdometerJumpsAreRejectedOrRebaselined) {
  TempDir dir;
  TinyReplayOptions options;
  options.duration_s = 5.0;
  options.odometer_glitch_at_s = 1.5;
  options.odometer_reset_at_s = 3.0;
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), options).ok());
  const Trajectory reference = LosslessReference(dir, options);
  ASSERT_EQ(WaitForExit(ForkDaemon(Replay(dir.File("replay"), dir.File("out"), true)), kRunTimeout),
            std::optional<int>(0));
  const Trajectory trajectory = ReadTrajectory(dir.File("out/latest/trajectory.tum"));
  Result<ReplyLine> last = ParseReplyLine(LastLine(dir.File("out/latest/status.log")));
  ASSERT_TRUE(last.ok());
  const Difference d = Compare(trajectory, reference);
  std::printf(
      "fault-matrix: odometer glitch + counter restart | odometry_rejected=%llu | trajectory vs "
      "a clean drive: %zu poses, max %.4f m | lost: the corrupt samples only\n",
      static_cast<unsigned long long>(Field(last->fields, "odometry_rejected")), d.compared,
      d.max_m);
  EXPECT_GE(Field(last->fields, "odometry_rejected"), 1U);
  EXPECT_GE(d.compared, reference.size() - 2);
  EXPECT_LT(d.max_m, 0.05);
}

// 4000 extra frames a second (what a saturated 500 kbit/s bus carries) for a second.
TEST(FaultMatrix, ACanBurstAtBusSpeedLosesNoScan) {
  TempDir dir;
  TinyReplayOptions options;
  options.duration_s = 5.0;
  options.can_burst_at_s = 1.5;
  options.can_burst_frames = 4000;
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), options).ok());
  const Trajectory reference = LosslessReference(dir, options);
  const pid_t pid = ForkDaemon(Replay(dir.File("replay"), dir.File("out"), false));
  ASSERT_EQ(WaitForExit(pid, kRunTimeout), std::optional<int>(0));
  Result<ReplyLine> last = ParseReplyLine(LastLine(dir.File("out/latest/status.log")));
  ASSERT_TRUE(last.ok());
  const Difference d = Compare(ReadTrajectory(dir.File("out/latest/trajectory.tum")), reference);
  std::printf(
      "fault-matrix: CAN burst at bus speed | can_frames=%llu odometry_drops=%llu "
      "scan_drops=%llu dropped_late=%llu | trajectory vs lossless max %.4f m over %zu poses | "
      "lost: nothing\n",
      static_cast<unsigned long long>(Field(last->fields, "can_frames")),
      static_cast<unsigned long long>(Field(last->fields, "odometry_drops")),
      static_cast<unsigned long long>(Field(last->fields, "scan_drops")),
      static_cast<unsigned long long>(Field(last->fields, "dropped_late")), d.max_m, d.compared);
  EXPECT_GE(Field(last->fields, "can_frames"), 4000U);
  EXPECT_EQ(Field(last->fields, "odometry_drops"), 0U);
  if (!Emulated()) {
    EXPECT_EQ(Field(last->fields, "scan_drops"), 0U);
    EXPECT_EQ(Field(last->fields, "dropped_late"), 0U);
  }
  EXPECT_LT(d.max_m, 0.04);
}

// The disk refuses writes mid-run (RLIMIT_FSIZE on the running daemon: every write past 4 kB
// fails as on a full disk; SIGXFSZ is ignored). Saves fail and are counted, the committed map
// stays loadable, the filter carries on; once writes work again the next save succeeds.
TEST(FaultMatrix, ADiskThatFillsDuringSavesKeepsTheCommittedMap) {
  TempDir dir;
  TinyReplayOptions options;
  options.duration_s = 6.0;
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), options).ok());
  RunOptions run = Replay(dir.File("replay"), dir.File("out"), false);
  run.config.output.map_save_period_s = 0.2;
  const pid_t pid = ForkDaemon(run);
  const std::string socket = dir.File("out/doa-slamd.sock");
  ASSERT_TRUE(WaitForSocket(socket, std::chrono::seconds(10)));
  Fields status;
  for (int i = 0; i < 100 && Field(status, "maps_saved") < 2; ++i) {
    SleepUntil(MonotonicNowNs() + 50'000'000);
    status = QueryStatus(socket);
  }
  ASSERT_GE(Field(status, "maps_saved"), 2U);
  const rlimit full{4096, RLIM_INFINITY};  // the soft limit: raising it back needs no privilege
  ASSERT_EQ(::prlimit(pid, RLIMIT_FSIZE, &full, nullptr), 0) << std::strerror(errno);
  for (int i = 0; i < 100 && Field(status, "save_failures") < 2; ++i) {
    SleepUntil(MonotonicNowNs() + 50'000'000);
    status = QueryStatus(socket);
  }
  const Fields during = status;
  Result<slam::MapImage> committed = LoadMap(dir.File("out/latest/map.yaml"));
  const rlimit unlimited{RLIM_INFINITY, RLIM_INFINITY};
  ASSERT_EQ(::prlimit(pid, RLIMIT_FSIZE, &unlimited, nullptr), 0) << std::strerror(errno);
  const std::int64_t freed_ns = MonotonicNowNs();
  std::int64_t saved_again_ns = 0;
  for (int i = 0; i < 100; ++i) {
    SleepUntil(MonotonicNowNs() + 20'000'000);
    status = QueryStatus(socket);
    if (Field(status, "maps_saved") > Field(during, "maps_saved")) {
      saved_again_ns = MonotonicNowNs();
      break;
    }
  }
  ASSERT_EQ(WaitForExit(pid, kRunTimeout), std::optional<int>(0));
  std::printf(
      "fault-matrix: disk full during saves | save_failures=%llu, pose_quality=%s throughout | "
      "lost: nothing committed (map generation %llu loads) | next save %.2f s after space "
      "returned\n",
      static_cast<unsigned long long>(Field(during, "save_failures")),
      during.count("pose_quality") ? during.at("pose_quality").c_str() : "?",
      static_cast<unsigned long long>(Field(during, "map_generation")),
      static_cast<double>(saved_again_ns - freed_ns) * 1e-9);
  EXPECT_GE(Field(during, "save_failures"), 2U);
  EXPECT_EQ(during.count("pose_quality") ? during.at("pose_quality") : "", "tracking");
  ASSERT_TRUE(committed.ok()) << committed.error().message;
  EXPECT_GT(saved_again_ns, 0) << "saves work again once the disk has room";
  EXPECT_TRUE(LoadMap(dir.File("out/latest/map.yaml")).ok());
  EXPECT_TRUE(std::filesystem::exists(dir.File("out/latest/clean-stop")));
}

// SIGTERM while clients flood the socket and a CAN burst is on the bus: still a clean stop
// within the bound, with everything processed so far saved.
TEST(FaultMatrix, SigtermUnderLoadIsStillACleanStop) {
  TempDir dir;
  TinyReplayOptions options;
  options.duration_s = 6.0;
  options.can_burst_at_s = 1.0;
  options.can_burst_frames = 8000;
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), options).ok());
  const pid_t pid = ForkDaemon(Replay(dir.File("replay"), dir.File("out"), false));
  const std::string socket = dir.File("out/doa-slamd.sock");
  ASSERT_TRUE(WaitForSocket(socket, std::chrono::seconds(10)));
  std::atomic<bool> stop{false};
  std::vector<std::thread> clients;
  for (int c = 0; c < 3; ++c) {
    clients.emplace_back([&] {
      while (!stop.load()) {
        Result<ControlClient> client = ControlClient::Connect(socket);
        if (!client.ok()) return;
        for (int i = 0; i < 50 && !stop.load(); ++i) {
          if (!client->Request("status", 2000).ok()) break;
        }
      }
    });
  }
  SleepUntil(MonotonicNowNs() + 1'500'000'000);
  const std::uint64_t scans_before = Field(QueryStatus(socket), "slam_scans");
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  const std::int64_t signalled_ns = MonotonicNowNs();
  const std::optional<int> code = WaitForExit(pid, std::chrono::seconds(20));
  const double stop_s = static_cast<double>(MonotonicNowNs() - signalled_ns) * 1e-9;
  stop.store(true);
  for (std::thread& t : clients) t.join();
  ASSERT_EQ(code, std::optional<int>(0));
  const Trajectory trajectory = ReadTrajectory(dir.File("out/latest/trajectory.tum"));
  std::printf(
      "fault-matrix: SIGTERM under load | exit 0 after %.2f s (bound 5 s), clean-stop written | "
      "lost: nothing (%zu poses saved, %llu processed before the signal)\n",
      stop_s, trajectory.size(), static_cast<unsigned long long>(scans_before));
  EXPECT_LT(stop_s, 5.0);
  EXPECT_GE(trajectory.size(), scans_before);
  EXPECT_TRUE(std::filesystem::exists(dir.File("out/latest/clean-stop")));
  EXPECT_TRUE(LoadMap(dir.File("out/latest/map.yaml")).ok());
}

}  // namespace
}  // namespace doa::daemon::testing
