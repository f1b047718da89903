// doa-slamd's start-up wiring: state directories and run folder, the degeneracy source and the
// filter (resumed after an unclean stop), the inputs (recorded when [record] is on), the reader
// and SLAM threads, the live view, the control socket and the real-time settings.
#include <signal.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <future>

#include "common/monotonic_clock.h"
#include "daemon/daemon_process.h"
#include "daemon/realtime.h"
#include "daemon/resume_state.h"
#include "nn/factor_source/network_source.h"

namespace doa::daemon {
namespace {

// Disk jobs waiting at once: one periodic save, the pending save-map requests, and room.
constexpr std::size_t kMaxDiskJobs = 20;

DropPolicy PolicyOf(const std::string& name) {
  return name == "drop-newest" ? DropPolicy::kDropNewest : DropPolicy::kDropOldest;
}

}  // namespace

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
  MapSaverOptions saver_options;
  saver_options.state_dir = config_.output.state_dir;
  saver_options.run_dir = run_dir_;
  saver_options.write_trajectory = config_.output.write_trajectory;
  saver_options.save_map_min_interval_s = config_.control.save_map_min_interval_s;
  saver_options.max_pending_saves = static_cast<std::size_t>(config_.control.max_pending_saves);
  saver_.emplace(std::move(saver_options), *map_store_, *disk_,
                 [this](ControlServer::ClientId client, std::string_view line) {
                   server_->Reply(client, line);
                 });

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
  HealthMonitorOptions monitor_options;
  monitor_options.lidar_silence_timeout_s = config_.lidar.silence_timeout_s;
  monitor_options.odometry_silence_timeout_s = config_.odometry.silence_timeout_s;
  monitor_options.lossless = lossless_;
  monitor_.emplace(
      monitor_options, health_, notifier_,
      InputProbe{[this] { return lidar_->Describe(); }, [this] { return lidar_->LastError(); },
                 [this] { return lidar_->ended(); }},
      InputProbe{[this] { return odometry_reader_->Describe(); },
                 [this] { return odometry_reader_->LastError(); },
                 [this] { return odometry_reader_->ended(); }},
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

}  // namespace doa::daemon
