// Issue 23 item 1: a restart keeps the map. A drive cut in two — the daemon SIGKILLed in the
// middle, restarted on the rest of the drive — must continue the uninterrupted run's map and
// trajectory (resume) instead of starting a new map at the origin, and a later run never
// overwrites an earlier run's files.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <filesystem>

#include "common/monotonic_clock.h"
#include "daemon/map_store.h"
#include "daemon/resume_state.h"
#include "daemon_harness.h"
#include "replay_fixture.h"
#include "temp_dir.h"

namespace doa::daemon::testing {
namespace {

constexpr auto kRunTimeout = std::chrono::seconds(120);

RunOptions Lossless(const std::string& folder, const std::string& out) {
  RunOptions run;
  run.config = SmallTestConfig();
  run.config_from_file = true;
  run.config.output.status_log = true;
  run.replay.folder = folder;
  run.replay.as_fast_as_possible = true;
  run.out_dir = out;
  run.realtime = false;
  return run;
}

struct Difference {
  std::size_t compared = 0;
  double rms_m = 0.0;
  double max_m = 0.0;
};

// Poses of `tested` against the reference pose with the same stamp (the same scans).
Difference Compare(const Trajectory& tested, const Trajectory& reference) {
  Difference d;
  double sum = 0.0;
  for (const StampedPose& t : tested) {
    for (const StampedPose& r : reference) {
      if (std::abs(r.stamp_s - t.stamp_s) > 1e-6) continue;
      const double e = std::hypot(t.pose.x_m - r.pose.x_m, t.pose.y_m - r.pose.y_m);
      sum += e * e;
      d.max_m = std::max(d.max_m, e);
      ++d.compared;
      break;
    }
  }
  if (d.compared > 0) d.rms_m = std::sqrt(sum / static_cast<double>(d.compared));
  return d;
}

TEST(DaemonResume, ADriveCutInTwoContinuesTheUninterruptedRun) {
  TempDir dir;
  TinyReplayOptions whole;
  whole.duration_s = 8.0;
  ASSERT_TRUE(WriteTinyReplay(dir.File("whole"), whole).ok());

  // The uninterrupted run.
  ASSERT_EQ(
      WaitForExit(ForkDaemon(Lossless(dir.File("whole"), dir.File("reference"))), kRunTimeout),
      std::optional<int>(0));
  const Trajectory reference = ReadTrajectory(dir.File("reference/latest/trajectory.tum"));
  ASSERT_GT(reference.size(), 60U);

  // The same drive, killed once a map with its resume state has been saved mid-way.
  RunOptions first = Lossless(dir.File("whole"), dir.File("out"));
  first.config.output.map_save_period_s = 0.05;
  first.replay.as_fast_as_possible = false;  // real time: the kill lands mid-drive
  const pid_t killed = ForkDaemon(first);
  const std::string state = dir.File("out/runs/000001/resume.state");
  const std::int64_t deadline_ns = MonotonicNowNs() + 60'000'000'000;
  Result<ResumeState> saved = Error{"not saved"};
  while (MonotonicNowNs() < deadline_ns) {
    if (std::filesystem::exists(state)) {
      saved = ReadResumeState(state);
      if (saved.ok() && saved->point.stamp_ns >= kTinyReplayStartNs + 3'000'000'000) break;
    }
    SleepUntil(MonotonicNowNs() + 20'000'000);
  }
  ::kill(killed, SIGKILL);
  ASSERT_EQ(WaitForExit(killed, kRunTimeout), std::nullopt);
  ASSERT_TRUE(std::filesystem::exists(state));
  saved = ReadResumeState(state);  // what the kill left: the newest committed save
  ASSERT_TRUE(saved.ok()) << saved.error().message;
  const std::int64_t cut_ns = saved->point.stamp_ns;
  ASSERT_LT(cut_ns, kTinyReplayStartNs + 7'000'000'000) << "killed too late to test a resume";
  const Trajectory before_kill = ReadTrajectory(dir.File("out/runs/000001/trajectory.tum"));
  ASSERT_FALSE(before_kill.empty());

  // The rest of the drive from the saved moment on (the robot stood still while the daemon was
  // down), as a restart sees it: the odometer counts on, the map frame is the daemon's.
  TinyReplayOptions rest = whole;
  rest.start_s = static_cast<double>(cut_ns - kTinyReplayStartNs) * 1e-9 + 0.09;
  ASSERT_TRUE(WriteTinyReplay(dir.File("rest"), rest).ok());
  const pid_t restarted = ForkDaemon(Lossless(dir.File("rest"), dir.File("out")));
  ASSERT_EQ(WaitForExit(restarted, kRunTimeout), std::optional<int>(0));
  const Trajectory resumed = ReadTrajectory(dir.File("out/runs/000002/trajectory.tum"));
  const std::string status = LastLine(dir.File("out/runs/000002/status.log"));
  EXPECT_NE(status.find(" run=000002 resumed_from=000001 "), std::string::npos) << status;

  // Starting over instead (resume = false): a new map whose origin is wherever the robot is.
  RunOptions fresh = Lossless(dir.File("rest"), dir.File("fresh"));
  fresh.config.output.resume = false;
  ASSERT_EQ(WaitForExit(ForkDaemon(fresh), kRunTimeout), std::optional<int>(0));
  const Trajectory started_over = ReadTrajectory(dir.File("fresh/latest/trajectory.tum"));

  const Difference resumed_vs_reference = Compare(resumed, reference);
  const Difference over_vs_reference = Compare(started_over, reference);
  const Difference before_vs_reference = Compare(before_kill, reference);
  std::printf(
      "cut at %.2f s: before the kill %zu poses rms %.4f m; resumed %zu poses rms %.4f m max "
      "%.4f m; started over rms %.4f m max %.4f m\n",
      static_cast<double>(cut_ns - kTinyReplayStartNs) * 1e-9, before_vs_reference.compared,
      before_vs_reference.rms_m, resumed_vs_reference.compared, resumed_vs_reference.rms_m,
      resumed_vs_reference.max_m, over_vs_reference.rms_m, over_vs_reference.max_m);
  EXPECT_GE(resumed_vs_reference.compared, resumed.size() - 1);
  EXPECT_GT(resumed_vs_reference.compared, 20U);
  EXPECT_LT(resumed_vs_reference.max_m, 0.05) << "resumed: the map and pose carry on";
  EXPECT_GT(over_vs_reference.max_m, 0.5) << "a new map starts at the origin";
  // The killed run's files are as the kill left them, and `latest` names the newest run.
  EXPECT_FALSE(std::filesystem::exists(dir.File("out/runs/000001/clean-stop")));
  EXPECT_TRUE(std::filesystem::exists(dir.File("out/runs/000002/clean-stop")));
  EXPECT_EQ(ReadTrajectory(dir.File("out/runs/000001/trajectory.tum")).size(), before_kill.size());
  EXPECT_EQ(std::filesystem::read_symlink(dir.File("out/latest")).string(), "runs/000002");
}

// A clean stop is not resumed: the next run starts a new map (and keeps the old one).
TEST(DaemonResume, ACleanStopStartsANewMap) {
  TempDir dir;
  TinyReplayOptions drive;
  drive.duration_s = 3.0;
  ASSERT_TRUE(WriteTinyReplay(dir.File("replay"), drive).ok());
  for (int run = 0; run < 2; ++run) {
    ASSERT_EQ(WaitForExit(ForkDaemon(Lossless(dir.File("replay"), dir.File("out"))), kRunTimeout),
              std::optional<int>(0));
  }
  const std::string status = LastLine(dir.File("out/runs/000002/status.log"));
  EXPECT_NE(status.find(" resumed_from=none "), std::string::npos) << status;
  EXPECT_EQ(ReadText(dir.File("out/runs/000001/trajectory.tum")),
            ReadText(dir.File("out/runs/000002/trajectory.tum")))
      << "the same drive from scratch twice";
}

}  // namespace
}  // namespace doa::daemon::testing
