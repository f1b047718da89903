// doa-slamd end to end on a tiny replay folder: played as fast as possible (lossless and
// deterministic), and played in real time through a pseudo-terminal into the `fd` lidar source
// with the CAN frames from the candump log, as on a desk.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/monotonic_clock.h"
#include "daemon/map_store.h"
#include "daemon_harness.h"
#include "drivers/m10p/fd_byte_source.h"
#include "drivers/m10p/m10p_index.h"
#include "replay_fixture.h"
#include "sim/replay_reader.h"
#include "slam/degeneracy_source.h"
#include "slam/particle_filter.h"
#include "temp_dir.h"

namespace doa::daemon::testing {
namespace {

constexpr auto kRunTimeout = std::chrono::seconds(60);

RunOptions ReplayRun(const std::string& folder, const std::string& out, bool fast) {
  RunOptions run;
  run.config = SmallTestConfig();
  run.config_from_file = true;
  run.config.output.status_log = true;
  run.replay.folder = folder;
  run.replay.as_fast_as_possible = fast;
  run.out_dir = out;
  run.realtime = false;
  return run;
}

// The motion between the first pose and each later one, against the truth's: the filter's
// map frame starts wherever the first reading puts it.
void ExpectFollowsTheRoute(const Trajectory& trajectory, const TinyReplayOptions& options,
                           double tolerance_m, double tolerance_rad) {
  ASSERT_FALSE(trajectory.empty());
  const auto truth_at = [&](double stamp_s) {
    return TinyReplayTruePose(options, SecondsToNs(stamp_s));
  };
  const Pose2D first = trajectory.front().pose;
  const Pose2D first_truth = truth_at(trajectory.front().stamp_s);
  double worst_m = 0.0;
  double worst_rad = 0.0;
  for (const StampedPose& stamped : trajectory) {
    const Pose2D moved = Between(first, stamped.pose);
    const Pose2D truth = Between(first_truth, truth_at(stamped.stamp_s));
    worst_m = std::max(worst_m, std::hypot(moved.x_m - truth.x_m, moved.y_m - truth.y_m));
    worst_rad = std::max(worst_rad, std::abs(NormalizeAngleRad(moved.yaw_rad - truth.yaw_rad)));
  }
  EXPECT_LT(worst_m, tolerance_m);
  EXPECT_LT(worst_rad, tolerance_rad);
}

TEST(DaemonReplay, AsFastAsPossibleIsDeterministicAndFollowsTheRoute) {
  TempDir dir;
  const TinyReplayOptions options;
  Result<TinyReplay> replay = WriteTinyReplay(dir.File("replay"), options);
  ASSERT_TRUE(replay.ok()) << replay.error().message;

  for (const char* out : {"out-a", "out-b"}) {
    const pid_t pid = ForkDaemon(ReplayRun(dir.File("replay"), dir.File(out), true));
    ASSERT_EQ(WaitForExit(pid, kRunTimeout), std::optional<int>(0)) << out;
  }
  const std::string first = ReadText(dir.File("out-a/latest/trajectory.tum"));
  EXPECT_EQ(first, ReadText(dir.File("out-b/latest/trajectory.tum")))
      << "a lossless replay must give the same trajectory every time";
  const Trajectory trajectory = ReadTrajectory(dir.File("out-a/latest/trajectory.tum"));
  // Every revolution but the partial first one and the last (no odometry after it).
  EXPECT_GE(trajectory.size() + 3, replay->revolutions);
  ExpectFollowsTheRoute(trajectory, options, 0.05, 0.03);

  Result<slam::MapImage> map = LoadMap(dir.File("out-a/latest/map.yaml"));
  ASSERT_TRUE(map.ok()) << map.error().message;
  const auto occupied = std::count(map->pixels.begin(), map->pixels.end(), slam::kPixelOccupied);
  EXPECT_GT(occupied, 100) << "the walls should be in the map";

  // The status log's last line tells the truth about the run.
  const std::string last = LastLine(dir.File("out-a/latest/status.log"));
  EXPECT_NE(last.find("lidar_parse_errors=0"), std::string::npos) << last;
  EXPECT_NE(last.find("scan_drops=0"), std::string::npos) << last;
  EXPECT_NE(last.find("odometry_drops=0"), std::string::npos) << last;
  EXPECT_NE(last.find(fmt::format("slam_scans={} ", trajectory.size())), std::string::npos) << last;
}

// The offline reference: the replay folder decoded by the simulator's drivers-based reader
// (sim/replay_reader.h, what doa-offline reads for a replay folder) and run through the filter
// on one thread, exactly as doa-offline's loop does. The daemon's lossless replay, with its
// threads, queues and odometry ring, must give the same trajectory to the last digit.
TEST(DaemonReplay, LosslessReplayEqualsTheOfflineReference) {
  TempDir dir;
  const TinyReplayOptions options;
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), options).ok());
  const RunOptions run = ReplayRun(dir.File("replay"), dir.File("daemon"), true);
  ASSERT_EQ(WaitForExit(ForkDaemon(run), kRunTimeout), std::optional<int>(0));

  auto reader = sim::ReplayFolderReader::Open(dir.File("replay"));
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  slam::FilterConfig filter_config = run.config.filter;
  filter_config.laser_mount = (*reader)->laser_mount();
  auto filter = slam::ParticleFilter::Create(filter_config, run.config.seed);
  ASSERT_TRUE(filter.ok()) << filter.error().message;
  slam::OffSource off;
  auto joined = std::make_unique<sim::JoinedScan>();
  std::size_t readings = 0;
  while (true) {
    Result<bool> next = (*reader)->Next(*joined);
    ASSERT_TRUE(next.ok()) << next.error().message;
    if (!*next) break;
    (*filter)->ProcessReading(joined->scan, joined->odometry_pose, off);
    ++readings;
  }
  Trajectory reference = (*filter)->BestTrajectory();
  std::stable_sort(
      reference.begin(), reference.end(),
      [](const StampedPose& a, const StampedPose& b) { return a.stamp_s < b.stamp_s; });
  ASSERT_GT(readings, 40U);
  // sim's reader discards the revolution still in the assembler when m10p.bin ends; the daemon
  // flushes it at the end of the stream (ScanAssembler::Flush) and processes it, since its
  // odometry is there. Every pose before it must be identical, to the last digit.
  const std::string daemon_text = ReadText(dir.File("daemon/latest/trajectory.tum"));
  const std::string reference_text = FormatTum(reference);
  ASSERT_EQ(daemon_text.compare(0, reference_text.size(), reference_text), 0)
      << "daemon:\n"
      << daemon_text << "reference:\n"
      << reference_text;
  const std::string extra = daemon_text.substr(reference_text.size());
  EXPECT_LE(std::count(extra.begin(), extra.end(), '\n'), 1) << extra;
}

// A reader or transport stall: the packets sampled during one second of a turn reach the
// daemon together when it ends, all stamped within a few milliseconds (what the emulated board
// showed when its host fell behind). The daemon must give those revolutions their sample times
// back (drivers/m10p/backlog_restamper.h) — otherwise the SLAM thread takes one odometry pose
// for a dozen scans sampled over a second — and then follow the same route as without the stall.
TEST(DaemonReplay, BacklogAfterAStallGetsItsSampleTimesBack) {
  TempDir dir;
  TinyReplayOptions options;
  options.angular_velocity_radps = 0.5;  // turning: a stamp a second late is 0.5 rad wrong
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), options).ok());
  ASSERT_TRUE(WriteTinyReplay(dir.File("stalled"), options).ok());
  Result<std::vector<m10p::PacketRecord>> records =
      m10p::ReadM10pIndexFile(dir.File("stalled/m10p.index"));
  ASSERT_TRUE(records.ok()) << records.error().message;
  const std::int64_t stall_begin_ns = records->front().stamp_ns + SecondsToNs(1.0);
  const std::int64_t stall_end_ns = stall_begin_ns + SecondsToNs(1.0);
  std::size_t delayed = 0;
  for (m10p::PacketRecord& record : *records) {
    if (record.stamp_ns >= stall_begin_ns && record.stamp_ns < stall_end_ns) {
      record.stamp_ns = stall_end_ns + static_cast<std::int64_t>(delayed++) * 10'000;
    }
  }
  ASSERT_GT(delayed, 250U) << "a second of packets (288/s)";
  ASSERT_TRUE(m10p::WriteM10pIndexFile(dir.File("stalled/m10p.index"), *records).ok());

  for (const char* name : {"replay", "stalled"}) {
    const RunOptions run = ReplayRun(dir.File(name), dir.File(std::string("out-") + name), true);
    ASSERT_EQ(WaitForExit(ForkDaemon(run), kRunTimeout), std::optional<int>(0)) << name;
  }
  const Trajectory steady = ReadTrajectory(dir.File("out-replay/latest/trajectory.tum"));
  const Trajectory stalled = ReadTrajectory(dir.File("out-stalled/latest/trajectory.tum"));
  ASSERT_GT(steady.size(), 30U);
  // Every revolution of each run has one of the other run within the restamper's slack (5 % of
  // a revolution per revolution of backlog): none kept a stamp from the stall's end, and none
  // of the stall's second is missing.
  const auto worst_nearest_s = [](const Trajectory& from, const Trajectory& to) {
    double worst_s = 0.0;
    for (const StampedPose& pose : from) {
      double nearest_s = 1e9;
      for (const StampedPose& other : to) {
        nearest_s = std::min(nearest_s, std::abs(other.stamp_s - pose.stamp_s));
      }
      worst_s = std::max(worst_s, nearest_s);
    }
    return worst_s;
  };
  const double worst_stamp_s =
      std::max(worst_nearest_s(stalled, steady), worst_nearest_s(steady, stalled));
  EXPECT_LT(worst_stamp_s, 0.06) << "a revolution kept a stamp from the stall's end";
  ExpectFollowsTheRoute(stalled, options, 0.05, 0.03);

  const std::string last = LastLine(dir.File("out-stalled/latest/status.log"));
  const std::size_t at = last.find("lidar_restamped=");
  ASSERT_NE(at, std::string::npos) << last;
  EXPECT_GE(std::stoul(last.substr(at + 16)), 10U) << last;
}

// The lidar bytes go through a pty at the rate m10p.index gives, into the daemon's `fd`
// source; the CAN log is paced on the same schedule and stamped on receipt. Receive stamps
// jitter by scheduling delays here, so the result is compared with the lossless replay within
// a tolerance instead of bit for bit.
TEST(DaemonReplay, PtyAndCandumpMatchTheLosslessReplay) {
  TempDir dir;
  TinyReplayOptions options;
  options.duration_s = 3.0;
  Result<TinyReplay> replay = WriteTinyReplay(dir.File("replay"), options);
  ASSERT_TRUE(replay.ok()) << replay.error().message;
  const pid_t reference = ForkDaemon(ReplayRun(dir.File("replay"), dir.File("reference"), true));
  ASSERT_EQ(WaitForExit(reference, kRunTimeout), std::optional<int>(0));

  Result<m10p::PtyPair> pty = m10p::OpenPtyPair();
  ASSERT_TRUE(pty.ok()) << pty.error().message;
  Result<std::vector<m10p::PacketRecord>> index =
      m10p::ReadM10pIndexFile(dir.File("replay/m10p.index"));
  ASSERT_TRUE(index.ok()) << index.error().message;
  const std::string bytes = ReadText(dir.File("replay/m10p.bin"));

  const std::int64_t start_ns = MonotonicNowNs() + 1'500'000'000;
  // One origin for both schedules, the earlier stream's first stamp: the CAN log starts 0.1 s
  // before the lidar, and its first frames must be delivered at their own times too.
  const std::int64_t origin_ns = replay->first_can_stamp_ns;
  RunOptions run;
  run.config = SmallTestConfig();
  run.config_from_file = true;
  run.config.lidar.source = "fd";
  run.config.lidar.device = pty->slave_path;
  run.config.odometry.source = "candump";
  run.config.odometry.candump_path = dir.File("replay/odom.candump");
  run.config.odometry.candump_start_mono_ns = start_ns;
  run.config.odometry.candump_origin_ns = origin_ns;
  run.out_dir = dir.File("pty");
  run.realtime = false;
  const pid_t pid = ForkDaemon(run, {pty->master_fd});
  ASSERT_TRUE(WaitForSocket(dir.File("pty/doa-slamd.sock"), std::chrono::seconds(10)));
  std::int64_t worst_lateness_ns = 0;
  for (std::size_t i = 0; i < index->size(); ++i) {
    const std::size_t begin = (*index)[i].offset_bytes;
    const std::size_t end = i + 1 < index->size() ? (*index)[i + 1].offset_bytes : bytes.size();
    const std::int64_t due_ns = start_ns + ((*index)[i].stamp_ns - origin_ns);
    SleepUntil(due_ns);
    worst_lateness_ns = std::max(worst_lateness_ns, MonotonicNowNs() - due_ns);
    ASSERT_EQ(::write(pty->master_fd, bytes.data() + begin, end - begin),
              static_cast<ssize_t>(end - begin));
  }
  // Let the last revolution's odometry arrive, then hang up: the daemon saves and exits 0.
  SleepUntil(MonotonicNowNs() + 300'000'000);
  ::close(pty->master_fd);
  ASSERT_EQ(WaitForExit(pid, kRunTimeout), std::optional<int>(0));

  const Trajectory expected = ReadTrajectory(dir.File("reference/latest/trajectory.tum"));
  const Trajectory actual = ReadTrajectory(dir.File("pty/latest/trajectory.tum"));
  ASSERT_FALSE(expected.empty());
  // Same scans, stamped on the pty side at their index time plus the delivery delay.
  const double shift_s = NsToSeconds(start_ns - origin_ns);
  std::size_t compared = 0;
  double worst_m = 0.0;
  double worst_rad = 0.0;
  for (const StampedPose& pose : actual) {
    const double stamp_s = pose.stamp_s - shift_s;
    const auto match = std::min_element(expected.begin(), expected.end(), [&](auto& a, auto& b) {
      return std::abs(a.stamp_s - stamp_s) < std::abs(b.stamp_s - stamp_s);
    });
    // Revolutions are 83 ms apart: a stamp further than 35 ms is one only this side has.
    if (std::abs(match->stamp_s - stamp_s) > 0.035) continue;
    ++compared;
    worst_m = std::max(
        worst_m, std::hypot(pose.pose.x_m - match->pose.x_m, pose.pose.y_m - match->pose.y_m));
    worst_rad =
        std::max(worst_rad, std::abs(NormalizeAngleRad(pose.pose.yaw_rad - match->pose.yaw_rad)));
  }
  std::printf(
      "pty vs lossless replay: %zu of %zu scans compared, max %.4f m, %.4f rad; writer at most "
      "%.1f ms late\n",
      compared, expected.size(), worst_m, worst_rad, static_cast<double>(worst_lateness_ns) * 1e-6);
  EXPECT_TRUE(LoadMap(dir.File("pty/latest/map.yaml")).ok());
  // A writer that could not keep the 288 packets/s schedule means the machine starved the test
  // of CPU; the daemon's lidar thread (SCHED_OTHER here) was then starved too, and its
  // assembler rightly ends revolutions at gaps over 100 ms. Pose equality means nothing then.
  if (worst_lateness_ns > 20'000'000) {
    GTEST_SKIP() << "the machine is too loaded to play 288 packets/s in real time (a packet "
                 << static_cast<double>(worst_lateness_ns) * 1e-6 << " ms late)";
  }
  // Receive stamps jitter with the scheduling of the writer and the daemon, which moves each
  // scan's odometry by (jitter x 0.3 m/s); the filter then follows its own particles.
  EXPECT_LT(worst_m, 0.04);
  EXPECT_LT(worst_rad, 0.03);
  // Real time leaves room for a revolution or two to be cut differently at the start and end,
  // or dropped (and counted) when a sanitizer makes the filter slower than the lidar. Under
  // qemu-user on the CI machine 31–35 of the 36 revolutions arrive (measured over 7 runs in
  // 2026-12; natively all of them), so up to 6 (1 s of the 3 s run) may be missing.
  EXPECT_GE(actual.size() + 6, expected.size());
  EXPECT_GE(compared + 6, expected.size());
  EXPECT_LE(compared, expected.size() + 2) << "revolutions were split: the daemon was starved";
}

}  // namespace
}  // namespace doa::daemon::testing
