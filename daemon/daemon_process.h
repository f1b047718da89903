// doa-slamd's process (daemon/daemon.h runs it): what it owns and the I/O thread's loop.
// daemon_startup.cc wires it up (inputs, filter, degeneracy source, socket, threads, real-time
// set-up); daemon.cc runs the loop and the bounded shutdown, with the pose stream
// (pose_publisher.h), the map saves (map_saver.h) and the health watch (health_monitor.h).
// Internal to the daemon library.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "daemon/channel.h"
#include "daemon/control_server.h"
#include "daemon/daemon.h"
#include "daemon/disk_writer.h"
#include "daemon/health.h"
#include "daemon/health_monitor.h"
#include "daemon/lidar_reader.h"
#include "daemon/liveview/live_view.h"
#include "daemon/map_saver.h"
#include "daemon/map_store.h"
#include "daemon/odometry_reader.h"
#include "daemon/pose_publisher.h"
#include "daemon/record/record_setup.h"
#include "daemon/run_store.h"
#include "daemon/sd_notify.h"
#include "daemon/slam_worker.h"
#include "daemon/stop_signals.h"

namespace doa::daemon {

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
  Status Start();
  Status StartThreads();
  void Loop();
  int Shutdown();

  std::string_view OverallState() const;
  void PublishScanPose();
  void PublishOdometryPose();
  void TrackHealth(std::int64_t now_ns);
  void StatusTick();
  void CollectSnapshot();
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
  // Before disk_: the disk thread's queued periodic saves run MapSaver code until it joins.
  std::optional<MapSaver> saver_;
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
  std::optional<HealthMonitor> monitor_;
  PosePublisher poses_{[this] { return monitor_->InputQuality(); }};
  std::int64_t start_ns_ = 0;
  std::string stop_reason_;
};

}  // namespace doa::daemon
