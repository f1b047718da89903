#include "daemon/daemon.h"

#include <fmt/format.h>
#include <signal.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "common/atomic_file.h"
#include "common/monotonic_clock.h"
#include "common/tum_trajectory.h"
#include "daemon/control_server.h"
#include "daemon/disk_writer.h"
#include "daemon/health.h"
#include "daemon/lidar_reader.h"
#include "daemon/liveview/live_view.h"
#include "daemon/map_store.h"
#include "daemon/odometry_reader.h"
#include "daemon/realtime.h"
#include "daemon/record/record_setup.h"
#include "daemon/resume_state.h"
#include "daemon/run_store.h"
#include "daemon/sd_notify.h"
#include "daemon/slam_worker.h"
#include "daemon/stop_signals.h"
#include "nn/factor_source/network_source.h"

namespace doa::daemon {
namespace {

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kMaxPollMs = 100;
// Disk jobs waiting at once: one periodic save, the pending save-map requests, and room.
constexpr std::size_t kMaxDiskJobs = 20;

// Error replies are free text on one line.
std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

DropPolicy PolicyOf(const std::string& name) {
  return name == "drop-newest" ? DropPolicy::kDropNewest : DropPolicy::kDropOldest;
}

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

class Daemon final : public ControlServer::Handler {
 public:
  explicit Daemon(const RunOptions& options);
  ~Daemon() override;
  int Run();

  std::string PoseReply() override;
  std::string StatusReply() override;
  std::optional<std::string> SaveMap(ControlServer::ClientId client,
                                     const std::string& path) override;

 private:
  struct SaveRequest {
    ControlServer::ClientId client = 0;
    std::string path;  // the resolved stem inside the state directory
    std::uint64_t request = 0;
    std::uint64_t ticket = 0;  // the disk job, once submitted
  };

  Status Start();
  Status StartThreads();
  void Loop();
  int Shutdown();

  PoseQuality Quality() const;
  std::string_view OverallState() const;
  void PublishScanPose();
  void PublishOdometryPose();
  void TrackHealth(std::int64_t now_ns);
  void StatusTick(std::int64_t now_ns);
  void WatchdogTick();
  void CollectSnapshot();
  void Serve(std::shared_ptr<const MapSnapshot> snapshot);
  void CollectDiskResults();
  Status SaveRun(const MapSnapshot& snapshot);
  void ResumeIfUnclean();
  Status ApplyRealtime(std::string_view name, const ThreadSettings& settings);

  RunOptions options_;
  DaemonConfig& config_;
  bool lossless_ = false;
  Health health_;
  StopSignals* signals_ = nullptr;
  SystemdNotifier notifier_;
  std::unique_ptr<ControlServer> server_;
  std::optional<RunStore> runs_;
  std::optional<MapStore> map_store_;
  std::unique_ptr<DiskWriter> disk_;
  std::string run_dir_;
  std::string resumed_from_ = "none";  // the run resumed from, or none
  std::string resume_error_;           // why a resume was not possible (status, log)
  std::unique_ptr<Channel<ReceivedScan>> scans_;
  std::unique_ptr<Channel<OdometrySample>> odometry_;
  std::unique_ptr<slam::ParticleFilter> filter_;
  std::unique_ptr<slam::DegeneracySource> source_;
  std::unique_ptr<LidarReader> lidar_;
  std::unique_ptr<OdometryReader> odometry_reader_;
  std::unique_ptr<SlamWorker> slam_;
  // [record] and [liveview] (null when off); both watch the SLAM thread through observers_.
  std::unique_ptr<Recorder> recorder_;
  std::unique_ptr<LiveView> liveview_;
  SlamObservers observers_;
  std::atomic<bool> stop_threads_{false};
  std::vector<std::thread> threads_;
  std::optional<HealthTracker> tracker_;
  std::int64_t start_ns_ = 0;
  std::string stop_reason_;

  // Pose stream state (I/O thread only).
  std::uint64_t scan_generation_ = 0;
  std::uint64_t odometry_generation_ = 0;
  std::uint64_t scan_sequence_ = 0;
  std::uint64_t odometry_sequence_ = 0;
  std::optional<PoseMessage> last_scan_message_;
  std::optional<PoseMessage> last_odometry_message_;
  // Map saves (I/O thread only; the writing happens on the disk thread).
  std::vector<SaveRequest> save_requests_;
  std::uint64_t periodic_request_ = 0;  // 0: none outstanding
  std::uint64_t periodic_ticket_ = 0;   // the periodic save being written, 0: none
  std::uint64_t maps_saved_ = 0;
  std::uint64_t map_generation_ = 0;
  std::uint64_t save_failures_ = 0;
  std::uint64_t saves_skipped_ = 0;     // periodic saves skipped: the previous one still writing
  std::uint64_t save_map_refused_ = 0;  // rate limit, pending bound, path outside the state dir
  std::int64_t last_save_map_ns_ = 0;
  std::string last_save_error_;
  // Watchdog: heartbeats at the last ping.
  std::uint64_t lidar_beat_ = 0;
  std::uint64_t odometry_beat_ = 0;
  std::uint64_t slam_beat_ = 0;
  bool watchdog_withheld_ = false;
  // Error counters already logged.
  std::uint64_t lidar_errors_logged_ = 0;
  std::uint64_t odometry_errors_logged_ = 0;
};

Daemon::Daemon(const RunOptions& options)
    : options_(options), config_(options_.config), notifier_(SystemdNotifier::FromEnvironment()) {
  if (!options_.out_dir.empty()) config_.output.state_dir = options_.out_dir;
  if (!options_.socket_path.empty()) {
    config_.output.socket_path = options_.socket_path;
  } else if (!options_.replay.folder.empty() || !options_.out_dir.empty()) {
    // A replay or a run with --out keeps everything, the socket too, in its own folder.
    config_.output.socket_path = config_.output.state_dir + "/doa-slamd.sock";
  }
  lossless_ = !options_.replay.folder.empty() && options_.replay.as_fast_as_possible;
}

Daemon::~Daemon() {
  stop_threads_.store(true);
  if (lidar_) lidar_->RequestShutdown();
  if (odometry_reader_) odometry_reader_->RequestShutdown();
  for (std::thread& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
  if (signals_ != nullptr) StopSignals::Uninstall();
}

Status Daemon::ApplyRealtime(std::string_view name, const ThreadSettings& settings) {
  if (!options_.realtime) return Status::Ok();
  Status status = ApplyThreadSettings(name, settings);
  if (status.ok()) return status;
  if (config_.realtime.on_failure == "fail") return status;
  spdlog::warn("{} (continuing: [realtime] on_failure = \"warn\")", status.error().message);
  return Status::Ok();
}

Status Daemon::Start() {
  start_ns_ = MonotonicNowNs();
  auto signals = StopSignals::Install();
  if (!signals.ok()) return signals.error();
  signals_ = *signals;

  if (!options_.replay.folder.empty()) {
    if (Status s = ApplyReplayMeta(options_.replay.folder, !options_.config_from_file, config_);
        !s) {
      return s;
    }
  }
  // A file-size limit (ulimit -f) must fail a save, not kill the daemon.
  ::signal(SIGXFSZ, SIG_IGN);
  std::error_code error;
  std::filesystem::create_directories(config_.output.state_dir, error);
  auto runs = RunStore::Open(config_.output.state_dir);
  if (!runs.ok()) return runs.error();
  runs_.emplace(std::move(*runs));
  run_dir_ = runs_->run_dir();
  auto store = MapStore::Open(run_dir_, config_.output.map_name);
  if (!store.ok()) return store.error();
  map_store_.emplace(std::move(*store));
  disk_ = std::make_unique<DiskWriter>(kMaxDiskJobs);

  // The degeneracy source first: it decides whether the matcher must compute Hessians.
  std::vector<slam::DegeneracySourceEntry> sources = slam::BuiltinDegeneracySources();
  slam::DegeneracySourceOptions source_options;
  source_options.hessian_threshold = config_.doa.hessian_threshold;
  if (config_.doa.source == "network") {
    if (Status s =
            nn::CheckNetworkParticleCount(static_cast<std::size_t>(config_.filter.particles));
        !s) {
      return Error{"[doa] source = \"network\": " + s.error().message};
    }
    nn::NetworkSourceOptions network;
    network.weights_path = config_.doa.weights;
    network.engine =
        config_.doa.engine == "fixed" ? nn::EngineKind::kFixed : nn::EngineKind::kFloat;
    auto made = nn::NetworkSource::Create(network);
    if (!made.ok()) return Error{"[doa] weights: " + made.error().message};
    source_ = std::move(*made);
  } else {
    auto entry = slam::FindDegeneracySource(sources, config_.doa.source);
    if (!entry.ok()) return entry.error();
    if ((*entry)->needs_hessian) config_.filter.matcher.compute_hessian = true;
    auto made = (*entry)->make(source_options);
    if (!made.ok()) return made.error();
    source_ = std::move(*made);
  }
  // Built on this thread, before any pinning: the filter's worker pool keeps the full CPU mask.
  auto filter = slam::ParticleFilter::Create(config_.filter, config_.seed);
  if (!filter.ok()) return Error{"[slam] " + filter.error().message};
  filter_ = std::move(*filter);
  ResumeIfUnclean();

  auto inputs = OpenInputs(config_, options_.replay);
  if (!inputs.ok()) return inputs.error();
  // The recording and live-view threads are not real-time: they get [realtime.io]'s class and
  // core, away from the readers' and the SLAM thread's.
  const auto io_thread = [this](const char* name) {
    return [this, name] {
      if (Status s = ApplyRealtime(name, config_.realtime.io); !s) {
        spdlog::warn("{}: {}", name, s.error().message);
      }
    };
  };
  if (config_.record.enabled) {  // a recording that cannot start does not stop the robot
    RecorderOptions record_options = RecorderOptionsFor(config_, lossless_);
    record_options.on_thread_start = io_thread("doa-record");
    auto recorder = Recorder::Start(record_options);
    if (recorder.ok()) {
      recorder_ = std::move(*recorder);
      inputs->lidar = recorder_->WrapLidar(std::move(inputs->lidar));
      inputs->odometry = recorder_->WrapCan(std::move(inputs->odometry));
      observers_.Add(recorder_.get());
    } else {
      spdlog::error("{} (running without recording)", recorder.error().message);
    }
  }

  scans_ = std::make_unique<Channel<ReceivedScan>>(
      static_cast<std::size_t>(config_.queues.scan_capacity), PolicyOf(config_.queues.scan_full));
  odometry_ = std::make_unique<Channel<OdometrySample>>(
      static_cast<std::size_t>(config_.queues.odometry_capacity),
      PolicyOf(config_.queues.odometry_full));
  LidarReaderOptions lidar_options;
  lidar_options.assembler = AssemblerOptions(config_.lidar);
  lidar_options.read_timeout = std::chrono::milliseconds(config_.lidar.read_timeout_ms);
  lidar_options.lossless = lossless_;
  lidar_ = std::make_unique<LidarReader>(std::move(inputs->lidar), lidar_options, *scans_,
                                         health_.lidar);
  OdometryReaderOptions odometry_options;
  odometry_options.integrator = IntegratorOptions(config_.odometry);
  odometry_options.read_timeout = std::chrono::milliseconds(config_.odometry.read_timeout_ms);
  odometry_options.lossless = lossless_;
  odometry_reader_ = std::make_unique<OdometryReader>(std::move(inputs->odometry), odometry_options,
                                                      *odometry_, health_.odometry);
  SlamWorkerOptions slam_options;
  slam_options.sync = config_.sync;
  slam_options.lossless = lossless_;
  slam_ = std::make_unique<SlamWorker>(*filter_, *source_, *scans_, *odometry_, slam_options,
                                       health_.slam);
  if (config_.liveview.enabled) {
    auto view = LiveView::Start({config_.liveview, config_.filter.laser_mount,
                                 std::to_string(MonotonicNowNs()), io_thread("doa-liveview")});
    if (view.ok()) {
      liveview_ = std::move(*view);
      observers_.Add(liveview_.get());
      spdlog::info("live view on ws://{}:{} (Foxglove WebSocket; status page http://{}:{}/)",
                   config_.liveview.bind_address, liveview_->port(), config_.liveview.bind_address,
                   liveview_->port());
    } else {
      spdlog::error("{} (running without the live view)", view.error().message);
    }
  }
  if (!observers_.empty()) slam_->SetObserver(&observers_);

  ControlLimits limits;
  limits.max_clients = static_cast<std::size_t>(config_.output.max_clients);
  limits.max_output_bytes = static_cast<std::size_t>(config_.control.max_output_bytes);
  limits.commands_per_poll = static_cast<std::size_t>(config_.control.commands_per_poll);
  limits.idle_timeout_s = config_.control.idle_timeout_s;
  auto server = ControlServer::Listen(config_.output.socket_path,
                                      static_cast<unsigned>(config_.output.socket_mode), limits);
  if (!server.ok()) return server.error();
  server_ = std::move(*server);

  if (options_.realtime && config_.realtime.mlockall) {
    if (Status s = LockMemory(); !s) {
      if (config_.realtime.on_failure == "fail") return s;
      spdlog::warn("{} (continuing: [realtime] on_failure = \"warn\")", s.error().message);
    }
  }
  tracker_.emplace(config_.lidar.silence_timeout_s, config_.odometry.silence_timeout_s,
                   MonotonicNowNs());
  return StartThreads();
}

// After an unclean stop (no clean-stop mark in the newest runs) the filter continues from the
// newest resume.state: its map, every particle at its pose. Anything unreadable starts a new map
// (the old files stay where they are) and says why.
void Daemon::ResumeIfUnclean() {
  const std::optional<std::uint64_t> from = runs_->ResumableRun();
  if (config_.output.resume && from) {
    const std::string path = runs_->RunDir(*from) + "/" + RunStore::kResumeFile;
    Result<ResumeState> state = ReadResumeState(path);
    Status resumed = state.ok() ? filter_->ResumeFrom(*state->grid, state->point.map_pose)
                                : Status(state.error());
    if (resumed.ok()) {
      resumed_from_ = runs_->RunName(*from);
      const Pose2D& pose = state->point.map_pose;
      spdlog::warn(
          "the previous run did not stop cleanly: resuming run {}'s map and pose (x={:.3f} "
          "y={:.3f} yaw={:.3f}, {} readings in)",
          resumed_from_, pose.x_m, pose.y_m, pose.yaw_rad, state->point.readings);
    } else {
      resume_error_ = resumed.error().message;
      spdlog::error("cannot resume: {}; starting a new map (the old files stay)", resume_error_);
    }
  } else if (from) {
    spdlog::info("the previous run did not stop cleanly; [output] resume = false: new map");
  }
  const std::size_t pruned = runs_->Prune(static_cast<std::size_t>(config_.output.keep_runs), from);
  if (pruned > 0) spdlog::info("removed the {} oldest run folder(s) ([output] keep_runs)", pruned);
}

Status Daemon::StartThreads() {
  std::vector<std::future<Status>> started;
  const auto launch = [&](const char* name, const ThreadSettings& settings, auto body) {
    auto promise = std::make_shared<std::promise<Status>>();
    started.push_back(promise->get_future());
    threads_.emplace_back([this, name, settings, body, promise] {
      promise->set_value(ApplyRealtime(name, settings));
      body();
    });
  };
  const RealtimeConfig& rt = config_.realtime;
  launch("doa-lidar", rt.lidar, [this] { lidar_->Run(stop_threads_); });
  launch("doa-odometry", rt.odometry, [this] { odometry_reader_->Run(stop_threads_); });
  launch("doa-slam", rt.slam, [this] {
    slam_->Run(stop_threads_, lidar_->ended_flag(), odometry_reader_->ended_flag());
  });
  Status result = ApplyRealtime("doa-io", rt.io);
  for (std::future<Status>& future : started) {
    Status status = future.get();
    if (result.ok() && !status.ok()) result = status;
  }
  return result;
}

PoseQuality Daemon::Quality() const {
  if (!last_scan_message_) return PoseQuality::kNone;
  if (lossless_) return PoseQuality::kTracking;
  if (tracker_->lidar_state() == InputState::kSilent) return PoseQuality::kOdometryOnly;
  if (tracker_->odometry_state() == InputState::kSilent) return PoseQuality::kHeld;
  return PoseQuality::kTracking;
}

std::string_view Daemon::OverallState() const {
  if (stop_threads_.load()) return "stopping";
  if (!last_scan_message_) return "starting";
  if (tracker_->lidar_state() == InputState::kSilent ||
      tracker_->odometry_state() == InputState::kSilent) {
    return "degraded";
  }
  return "running";
}

void Daemon::PublishScanPose() {
  const std::uint64_t generation = slam_->latest().Generation();
  if (generation == scan_generation_) return;
  scan_generation_ = generation;
  const ScanPose scan = slam_->latest().Load();
  PoseMessage message;
  message.kind = PoseKind::kScan;
  message.sequence = ++scan_sequence_;
  message.stamp_ns = scan.stamp_ns;
  message.pose = scan.map_pose;
  last_scan_message_ = message;
  last_scan_message_->quality = Quality();
  server_->Broadcast(FormatPoseLine(*last_scan_message_));
  if (liveview_) liveview_->OnScanPose(message.stamp_ns, message.pose);
}

// The latest scan pose carried forward by the odometry since its stamp:
//   pose = map_pose(scan) ⊕ (odometry(scan) ⊖ odometry(now)).
void Daemon::PublishOdometryPose() {
  if (!last_scan_message_) return;
  const std::uint64_t generation = odometry_reader_->latest().Generation();
  if (generation == odometry_generation_) return;
  odometry_generation_ = generation;
  const OdometrySample odometry = odometry_reader_->latest().Load();
  const ScanPose scan = slam_->latest().Load();
  PoseMessage message;
  message.kind = PoseKind::kOdometry;
  message.quality = Quality();
  message.sequence = ++odometry_sequence_;
  message.stamp_ns = odometry.stamp_ns;
  message.pose = Compose(scan.map_pose, Between(scan.odometry_pose, odometry.pose));
  last_odometry_message_ = message;
  server_->Broadcast(FormatPoseLine(message));
  if (liveview_) liveview_->OnOdometryPose(message.stamp_ns, message.pose);
}

std::string Daemon::PoseReply() {
  const PoseMessage* newest = nullptr;
  if (last_scan_message_) newest = &*last_scan_message_;
  if (last_odometry_message_ &&
      (newest == nullptr || last_odometry_message_->stamp_ns >= newest->stamp_ns)) {
    newest = &*last_odometry_message_;
  }
  if (newest == nullptr) return FormatPoseLine(PoseMessage{});
  PoseMessage reply = *newest;
  reply.quality = Quality();
  return FormatPoseLine(reply);
}

std::string Daemon::StatusReply() {
  const std::int64_t now_ns = MonotonicNowNs();
  const ControlStats& control = server_->stats();
  return fmt::format(
      "{} pose_quality={} doa={} run={} resumed_from={} maps_saved={} map_generation={} "
      "save_failures={} saves_skipped={} save_map_refused={} clients={} stream_lines_dropped={} "
      "clients_closed_slow={} clients_closed_idle={} clients_closed_long_line={} "
      "clients_refused={} commands={} status_lines_dropped={} uptime_s={:.1f}{}{}",
      tracker_->StatusLine(health_, now_ns, OverallState()), PoseQualityName(Quality()),
      source_->Name(), runs_->RunName(runs_->run_id()), resumed_from_, maps_saved_, map_generation_,
      save_failures_, saves_skipped_, save_map_refused_, server_->client_count(),
      control.stream_lines_dropped, control.closed_slow, control.closed_idle,
      control.closed_long_line, control.refused, control.commands, disk_->lines_dropped(),
      NsToSeconds(now_ns - start_ns_), liveview_ ? liveview_->StatusFields() : "",
      recorder_ ? recorder_->StatusFields() : "");
}

std::optional<std::string> Daemon::SaveMap(ControlServer::ClientId client,
                                           const std::string& path) {
  Result<std::string> stem = ResolveSaveMapPath(config_.output.state_dir, path);
  if (!stem.ok()) {
    ++save_map_refused_;
    return "error " + OneLine(stem.error().message);
  }
  const std::int64_t now_ns = MonotonicNowNs();
  const std::int64_t interval_ns = SecondsToNs(config_.control.save_map_min_interval_s);
  if (last_save_map_ns_ != 0 && now_ns - last_save_map_ns_ < interval_ns) {
    ++save_map_refused_;
    return fmt::format("error save-map refused: at most one per {:.1f} s (retry in {:.1f} s)",
                       config_.control.save_map_min_interval_s,
                       NsToSeconds(last_save_map_ns_ + interval_ns - now_ns));
  }
  if (save_requests_.size() >= static_cast<std::size_t>(config_.control.max_pending_saves)) {
    ++save_map_refused_;
    return fmt::format("error save-map refused: {} saves pending", save_requests_.size());
  }
  last_save_map_ns_ = now_ns;
  save_requests_.push_back({client, *stem, slam_->finished() ? 0 : slam_->RequestSnapshot(), 0});
  if (slam_->finished()) {
    // The SLAM thread has stopped serving snapshots: render here, the filter is idle.
    Serve(std::shared_ptr<const MapSnapshot>(slam_->SnapshotNow()));
  }
  return std::nullopt;
}

// The periodic save of this run: map generation, trajectory, resume state (disk thread).
Status Daemon::SaveRun(const MapSnapshot& snapshot) {
  Result<std::string> saved = map_store_->Save(snapshot.image);
  if (!saved.ok()) return saved.error();
  if (config_.output.write_trajectory) {
    if (Status s = WriteTumFile(run_dir_ + "/trajectory.tum", snapshot.trajectory); !s) return s;
  }
  if (snapshot.tiles.tile_count > 0) {
    Result<std::string> bytes = EncodeResumeState(snapshot.tiles, snapshot.point);
    if (!bytes.ok()) return bytes.error();
    if (Status s = WriteFileAtomically(run_dir_ + "/" + RunStore::kResumeFile, *bytes); !s) {
      return s;
    }
  }
  return Status::Ok();
}

void Daemon::Serve(std::shared_ptr<const MapSnapshot> snapshot) {
  if (periodic_request_ != 0 && snapshot->request >= periodic_request_) {
    periodic_request_ = 0;
    if (periodic_ticket_ != 0) {
      ++saves_skipped_;  // the last one is still being written: the disk is slow or full
    } else {
      MapStore* store = &*map_store_;
      std::optional<std::uint64_t> ticket = disk_->Submit([this, snapshot, store] {
        if (Status s = SaveRun(*snapshot); !s) return Result<std::string>(s.error());
        return Result<std::string>(std::to_string(store->generation()));
      });
      if (ticket) {
        periodic_ticket_ = *ticket;
      } else {
        ++saves_skipped_;
      }
    }
  }
  for (SaveRequest& request : save_requests_) {
    if (request.ticket != 0 || request.request > snapshot->request) continue;
    const std::string stem = request.path;
    std::optional<std::uint64_t> ticket =
        disk_->Submit([snapshot, stem] { return SaveMapPair(stem, snapshot->image); });
    if (ticket) {
      request.ticket = *ticket;
    } else {
      server_->Reply(request.client, "error save-map refused: the disk is busy");
      request.ticket = ~std::uint64_t{0};
    }
  }
  std::erase_if(save_requests_,
                [](const SaveRequest& request) { return request.ticket == ~std::uint64_t{0}; });
}

void Daemon::CollectDiskResults() {
  for (DiskWriter::Done& done : disk_->TakeDone()) {
    if (done.ticket == periodic_ticket_) {
      periodic_ticket_ = 0;
      if (done.result.ok()) {
        ++maps_saved_;
        map_generation_ = std::stoull(*done.result);
        last_save_error_.clear();
        spdlog::debug("map saved: {} generation {}", map_store_->yaml_path(), map_generation_);
      } else {
        ++save_failures_;
        // Logged when it changes, not every period of a full disk.
        if (done.result.error().message != last_save_error_) {
          spdlog::error("saving the map: {} (the last committed map stays)",
                        done.result.error().message);
        }
        last_save_error_ = done.result.error().message;
      }
      continue;
    }
    for (SaveRequest& request : save_requests_) {
      if (request.ticket != done.ticket) continue;
      if (done.result.ok()) {
        spdlog::info("map saved on request: {}", *done.result);
        server_->Reply(request.client, "ok saved=" + EscapeValue(*done.result));
      } else {
        server_->Reply(request.client, "error " + OneLine(done.result.error().message));
      }
      request.ticket = ~std::uint64_t{0};
    }
  }
  std::erase_if(save_requests_,
                [](const SaveRequest& request) { return request.ticket == ~std::uint64_t{0}; });
}

void Daemon::CollectSnapshot() {
  if (std::unique_ptr<MapSnapshot> snapshot = slam_->TakeSnapshot()) {
    const std::shared_ptr<const MapSnapshot> shared(std::move(snapshot));
    Serve(shared);
    // The live view shares the snapshot's image (no copy).
    if (liveview_) liveview_->OnMap(std::shared_ptr<const slam::MapImage>(shared, &shared->image));
  }
  CollectDiskResults();
}

void Daemon::TrackHealth(std::int64_t now_ns) {
  HealthTracker::Transition transition = tracker_->Update(health_, now_ns);
  // In a lossless replay the readers wait for the SLAM thread: gaps are expected, not faults.
  if (lossless_) transition = {};
  if (transition.lidar_changed) {
    switch (tracker_->lidar_state()) {
      case InputState::kSilent: {
        const std::string error = lidar_->LastError();
        spdlog::warn(
            "lidar silent for more than {:.2f} s ({}): publishing the odometry-only pose{}",
            config_.lidar.silence_timeout_s, lidar_->Describe(),
            error.empty() ? "" : "; last error: " + error);
        break;
      }
      case InputState::kOk:
        spdlog::info("lidar: scans arriving from {}", lidar_->Describe());
        break;
      case InputState::kWaiting:
        break;
    }
  }
  if (transition.odometry_changed) {
    switch (tracker_->odometry_state()) {
      case InputState::kSilent: {
        const std::string error = odometry_reader_->LastError();
        spdlog::warn("odometry silent for more than {:.2f} s ({}): holding scans{}",
                     config_.odometry.silence_timeout_s, odometry_reader_->Describe(),
                     error.empty() ? "" : "; last error: " + error);
        break;
      }
      case InputState::kOk:
        spdlog::info("odometry: samples arriving from {}", odometry_reader_->Describe());
        break;
      case InputState::kWaiting:
        break;
    }
  }
  if (transition.lidar_changed || transition.odometry_changed) {
    (void)notifier_.SetStatus(fmt::format("{}: lidar {}, odometry {}", OverallState(),
                                          InputStateName(tracker_->lidar_state()),
                                          InputStateName(tracker_->odometry_state())));
  }
}

void Daemon::StatusTick(std::int64_t now_ns) {
  const std::uint64_t lidar_errors = health_.lidar.read_errors.Get();
  if (lidar_errors != lidar_errors_logged_) {
    spdlog::warn("lidar: {} read error(s), last: {}", lidar_errors - lidar_errors_logged_,
                 lidar_->LastError());
    lidar_errors_logged_ = lidar_errors;
  }
  const std::uint64_t odometry_errors = health_.odometry.read_errors.Get();
  if (odometry_errors != odometry_errors_logged_) {
    spdlog::warn("odometry: {} read error(s), last: {}", odometry_errors - odometry_errors_logged_,
                 odometry_reader_->LastError());
    odometry_errors_logged_ = odometry_errors;
  }
  const std::string line = StatusReply();
  spdlog::debug("{}", line);
  const bool degraded = OverallState() == "degraded";
  if (liveview_) liveview_->OnStatus(line, degraded);
  if (recorder_) recorder_->RecordStatus(line, degraded);
  if (config_.output.status_log) disk_->AppendLine(run_dir_ + "/status.log", line);
  (void)notifier_.SetStatus(fmt::format(
      "{}: lidar {} {:.1f} Hz, odometry {} {:.1f} Hz, {} updates, a={:.2f}, Neff={:.1f}",
      OverallState(), InputStateName(tracker_->lidar_state()), tracker_->lidar_scan_rate_hz(),
      InputStateName(tracker_->odometry_state()), tracker_->odometry_rate_hz(),
      health_.slam.updates.Get(), health_.slam.factor.Get(), health_.slam.neff.Get()));
  static_cast<void>(now_ns);
}

// Pings only while every running thread is making progress: a wedged thread stops the pings
// and systemd restarts the service (WatchdogSec). A reader that ended its stream is done, and a
// lossless replay's readers may legitimately wait on the SLAM thread.
void Daemon::WatchdogTick() {
  const std::uint64_t lidar = health_.lidar.heartbeat.Get();
  const std::uint64_t odometry = health_.odometry.heartbeat.Get();
  const std::uint64_t slam = health_.slam.heartbeat.Get();
  std::vector<const char*> stuck;
  if (!lossless_ && !lidar_->ended() && lidar == lidar_beat_) stuck.push_back("lidar");
  if (!lossless_ && !odometry_reader_->ended() && odometry == odometry_beat_) {
    stuck.push_back("odometry");
  }
  if (!slam_->finished() && slam == slam_beat_) stuck.push_back("slam");
  lidar_beat_ = lidar;
  odometry_beat_ = odometry;
  slam_beat_ = slam;
  if (stuck.empty()) {
    if (watchdog_withheld_) spdlog::info("all threads making progress again");
    watchdog_withheld_ = false;
    (void)notifier_.Watchdog();
    return;
  }
  if (!watchdog_withheld_) {
    spdlog::error("thread(s) {} made no progress: withholding the systemd watchdog ping",
                  fmt::join(stuck, ", "));
  }
  watchdog_withheld_ = true;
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
      StatusTick(now_ns);
      advance(next_status_ns, status_period_ns, now_ns);
    }
    if (now_ns >= next_watchdog_ns) {
      WatchdogTick();
      advance(next_watchdog_ns, watchdog_period_ns, now_ns);
    }
    if (now_ns >= next_map_ns) {
      if (periodic_request_ == 0) periodic_request_ = slam_->RequestSnapshot();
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
  for (SaveRequest& request : save_requests_) request.request = 0;
  periodic_request_ = 0;  // saved below, on this thread
  Serve(snapshot);
  disk_->WaitIdle();
  CollectDiskResults();
  const Status saved = SaveRun(*snapshot);
  if (!saved.ok()) {
    spdlog::error("saving at exit: {}", saved.error().message);
  } else {
    map_generation_ = map_store_->generation();
    ++maps_saved_;
  }
  TrackHealth(MonotonicNowNs());
  StatusTick(MonotonicNowNs());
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

void SetUpLogging(const std::string& level) {
  auto logger = spdlog::stderr_logger_mt("doa-slamd");
  // Under systemd the journal adds time and unit; the time is kept for desk runs and replays.
  logger->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%l%$ %v");
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(logger);
}

}  // namespace

int RunDaemon(const RunOptions& options) {
  if (spdlog::get("doa-slamd") == nullptr) SetUpLogging(options.config.log_level);
  spdlog::set_level(spdlog::level::from_str(options.config.log_level));
  Daemon daemon(options);
  return daemon.Run();
}

}  // namespace doa::daemon
