#include "daemon/daemon.h"

#include <fmt/format.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>

#include "common/monotonic_clock.h"
#include "daemon/daemon_process.h"

namespace doa::daemon {
namespace {

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kMaxPollMs = 100;

// Arms a timer at shutdown: if saving and joining take longer than the configured bound, the
// process exits with kExitShutdownTimeout instead of hanging (systemd would SIGKILL it later
// anyway; this way the journal says why). The map from the last periodic save stays valid.
class ShutdownGuard {
 public:
  explicit ShutdownGuard(double timeout_s)
      : thread_([this, timeout_s] {
          std::unique_lock<std::mutex> lock(mutex_);
          const bool done = done_cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                                              [this] { return disarmed_; });
          if (!done) {
            spdlog::critical("shutdown took longer than {:.1f} s: exiting without finishing",
                             timeout_s);
            spdlog::default_logger()->flush();
            ::_exit(kExitShutdownTimeout);
          }
        }) {}
  ~ShutdownGuard() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      disarmed_ = true;
    }
    done_cv_.notify_all();
    thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool disarmed_ = false;
  std::thread thread_;
};

void SetUpLogging(const std::string& level) {
  auto logger = spdlog::stderr_logger_mt("doa-slamd");
  // Under systemd the journal adds time and unit; the time is kept for desk runs and replays.
  logger->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%l%$ %v");
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(logger);
}

}  // namespace

Daemon::~Daemon() {
  stop_threads_.store(true);
  if (lidar_) lidar_->RequestShutdown();
  if (odometry_reader_) odometry_reader_->RequestShutdown();
  for (std::thread& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
  if (signals_ != nullptr) StopSignals::Uninstall();
}

std::string_view Daemon::OverallState() const {
  return monitor_->OverallState(stop_threads_.load(), poses_.has_scan());
}

void Daemon::PublishScanPose() {
  if (std::optional<PoseMessage> message = poses_.OnScan(slam_->latest())) {
    server_->Broadcast(FormatPoseLine(*message));
    if (liveview_) liveview_->OnScanPose(message->stamp_ns, message->pose);
  }
}

void Daemon::PublishOdometryPose() {
  if (std::optional<PoseMessage> message =
          poses_.OnOdometry(odometry_reader_->latest(), slam_->latest())) {
    server_->Broadcast(FormatPoseLine(*message));
    if (liveview_) liveview_->OnOdometryPose(message->stamp_ns, message->pose);
  }
}

std::string Daemon::PoseReply() { return poses_.Reply(); }

std::string Daemon::StatusReply() {
  const std::int64_t now_ns = MonotonicNowNs();
  const ControlStats& control = server_->stats();
  return fmt::format(
      "{} pose_quality={} doa={} run={} resumed_from={} maps_saved={} map_generation={} "
      "save_failures={} saves_skipped={} save_map_refused={} clients={} stream_lines_dropped={} "
      "clients_closed_slow={} clients_closed_idle={} clients_closed_long_line={} "
      "clients_refused={} commands={} status_lines_dropped={} uptime_s={:.1f}{}{}",
      monitor_->StatusLine(now_ns, OverallState()), PoseQualityName(poses_.Quality()),
      source_->Name(), runs_->RunName(runs_->run_id()), resumed_from_, saver_->maps_saved(),
      saver_->map_generation(), saver_->save_failures(), saver_->saves_skipped(),
      saver_->save_map_refused(), server_->client_count(), control.stream_lines_dropped,
      control.closed_slow, control.closed_idle, control.closed_long_line, control.refused,
      control.commands, disk_->lines_dropped(), NsToSeconds(now_ns - start_ns_),
      liveview_ ? liveview_->StatusFields() : "", recorder_ ? recorder_->StatusFields() : "");
}

std::optional<std::string> Daemon::SaveMap(ControlServer::ClientId client,
                                           const std::string& path) {
  std::optional<std::string> refused = saver_->Request(client, path, MonotonicNowNs(), [this] {
    return slam_->finished() ? 0 : slam_->RequestSnapshot();
  });
  if (!refused && slam_->finished()) {
    // The SLAM thread has stopped serving snapshots: render here, the filter is idle.
    saver_->Serve(std::shared_ptr<const MapSnapshot>(slam_->SnapshotNow()));
  }
  return refused;
}

void Daemon::CollectSnapshot() {
  if (std::unique_ptr<MapSnapshot> snapshot = slam_->TakeSnapshot()) {
    const std::shared_ptr<const MapSnapshot> shared(std::move(snapshot));
    saver_->Serve(shared);
    // The live view shares the snapshot's image (no copy).
    if (liveview_) liveview_->OnMap(std::shared_ptr<const slam::MapImage>(shared, &shared->image));
  }
  saver_->CollectDone();
}

void Daemon::TrackHealth(std::int64_t now_ns) {
  monitor_->Track(now_ns, stop_threads_.load(), poses_.has_scan());
}

void Daemon::StatusTick() {
  monitor_->LogReadErrors();
  const std::string line = StatusReply();
  spdlog::debug("{}", line);
  const bool degraded = OverallState() == "degraded";
  if (liveview_) liveview_->OnStatus(line, degraded);
  if (recorder_) recorder_->RecordStatus(line, degraded);
  if (config_.output.status_log) disk_->AppendLine(run_dir_ + "/status.log", line);
  monitor_->NotifyStatus(OverallState());
}

void Daemon::Loop() {
  const std::int64_t pose_period_ns = SecondsToNs(1.0 / config_.output.odometry_pose_rate_hz);
  const std::int64_t status_period_ns = SecondsToNs(config_.output.status_period_s);
  const std::int64_t watchdog_period_ns =
      notifier_.watchdog_interval_us() > 0
          ? static_cast<std::int64_t>(static_cast<double>(notifier_.watchdog_interval_us()) *
                                      1000.0 * config_.watchdog_fraction)
          : kNever;
  const std::int64_t map_period_ns =
      config_.output.map_save_period_s > 0 ? SecondsToNs(config_.output.map_save_period_s) : kNever;
  std::int64_t now_ns = MonotonicNowNs();
  std::int64_t next_pose_ns = now_ns + pose_period_ns;
  std::int64_t next_status_ns = now_ns + status_period_ns;
  std::int64_t next_watchdog_ns =
      watchdog_period_ns == kNever ? kNever : now_ns + watchdog_period_ns;
  std::int64_t next_map_ns = map_period_ns == kNever ? kNever : now_ns + map_period_ns;
  // Absolute deadlines; a late tick is not repeated to catch up.
  const auto advance = [](std::int64_t& next, std::int64_t period, std::int64_t now) {
    next = std::max(next + period, now + 1);
  };
  while (!signals_->stop_requested()) {
    const std::int64_t deadline_ns =
        std::min({next_pose_ns, next_status_ns, next_watchdog_ns, next_map_ns});
    const std::int64_t timeout_ms =
        std::clamp<std::int64_t>((deadline_ns - now_ns) / 1'000'000, 0, kMaxPollMs);
    if (server_->Poll(static_cast<int>(timeout_ms), signals_->wake_fd(), *this)) {
      signals_->DrainWakeFd();
    }
    now_ns = MonotonicNowNs();
    TrackHealth(now_ns);
    PublishScanPose();
    CollectSnapshot();
    if (now_ns >= next_pose_ns) {
      PublishOdometryPose();
      advance(next_pose_ns, pose_period_ns, now_ns);
    }
    if (now_ns >= next_status_ns) {
      StatusTick();
      advance(next_status_ns, status_period_ns, now_ns);
    }
    if (now_ns >= next_watchdog_ns) {
      monitor_->WatchdogTick(slam_->finished());
      advance(next_watchdog_ns, watchdog_period_ns, now_ns);
    }
    if (now_ns >= next_map_ns) {
      if (!saver_->periodic_pending()) saver_->RequestPeriodic(slam_->RequestSnapshot());
      advance(next_map_ns, map_period_ns, now_ns);
    }
    // The live view's map comes from the same snapshots (CollectSnapshot), asked for only
    // while someone watches /map.
    if (liveview_ && liveview_->WantsMap(now_ns)) (void)slam_->RequestSnapshot();
    if (slam_->finished()) {
      PublishScanPose();
      stop_reason_ = "the lidar stream ended and every scan is processed";
      return;
    }
  }
  const int signal_number = signals_->signal_number();
  stop_reason_ =
      signal_number != 0 ? fmt::format("signal {}", ::strsignal(signal_number)) : "stop requested";
}

int Daemon::Shutdown() {
  spdlog::info("stopping ({}): saving map and trajectory", stop_reason_);
  (void)notifier_.Stopping("saving map and trajectory");
  const ShutdownGuard guard(config_.shutdown_timeout_s);
  stop_threads_.store(true);
  lidar_->RequestShutdown();
  odometry_reader_->RequestShutdown();
  for (std::thread& thread : threads_) thread.join();
  threads_.clear();
  const std::shared_ptr<const MapSnapshot> snapshot(slam_->SnapshotNow());
  // Requests still waiting get this last map; then the disk thread finishes everything queued.
  saver_->Flush(snapshot);  // the periodic save is this one, on this thread
  const Status saved = saver_->SaveFinal(*snapshot);
  if (!saved.ok()) spdlog::error("saving at exit: {}", saved.error().message);
  TrackHealth(MonotonicNowNs());
  StatusTick();
  if (liveview_) liveview_->Stop();
  if (recorder_) {
    if (Status s = recorder_->Close(); !s) spdlog::error("{}", s.error().message);
    spdlog::info("recording closed{}", recorder_->StatusFields());
  }
  disk_->WaitIdle();
  spdlog::info("{}", StatusReply());
  // Only now is the run complete: the next start begins a new map instead of resuming.
  if (saved.ok()) {
    if (Status s = runs_->MarkCleanStop(stop_reason_); !s) {
      spdlog::error("marking the clean stop: {}", s.error().message);
    }
  }
  const slam::FilterStats stats = filter_->Stats();
  spdlog::info("stopped: {} readings, {} updates, {} resamples; map {}, trajectory {} poses",
               stats.readings, stats.updates, stats.resamples, map_store_->yaml_path(),
               snapshot->trajectory.size());
  return saved.ok() ? kExitOk : kExitFailure;
}

int Daemon::Run() {
  if (Status s = Start(); !s) {
    spdlog::error("{}", s.error().message);
    (void)notifier_.SetStatus("start-up failed: " + s.error().message);
    return kExitFailure;
  }
  spdlog::info(
      "doa-slamd running: lidar {}, odometry {}, doa {}, {} particles, socket {}, run {}{}",
      lidar_->Describe(), odometry_reader_->Describe(), source_->Name(), config_.filter.particles,
      server_->path(), run_dir_,
      resumed_from_ == "none" ? "" : " (resumed from run " + resumed_from_ + ")");
  (void)notifier_.Ready("waiting for lidar and odometry");
  Loop();
  return Shutdown();
}

int RunDaemon(const RunOptions& options) {
  if (spdlog::get("doa-slamd") == nullptr) SetUpLogging(options.config.log_level);
  spdlog::set_level(spdlog::level::from_str(options.config.log_level));
  Daemon daemon(options);
  return daemon.Run();
}

}  // namespace doa::daemon
