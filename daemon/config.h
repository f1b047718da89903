// doa-slamd's configuration: one TOML file (config/doa-slamd.toml documents every key with its
// default). LoadConfig checks every key's type and range, rejects unknown keys naming key and
// line, and returns a DaemonConfig the threads take their numbers from.
#pragma once

#include <cstdint>
#include <string>

#include "common/result.h"
#include "daemon/liveview/liveview_config.h"
#include "daemon/record/record_config.h"
#include "slam/filter_config.h"
#include "slam/operating_point.h"

namespace doa::daemon {

struct LidarConfig {
  std::string source = "serial";  // "serial" (libserialport) or "fd" (pty, pipe, FIFO, file)
  std::string device = "/dev/lidar";
  std::int64_t baud = 500000;
  // M10P geometry (drivers/m10p/m10p_geometry.h).
  bool clockwise = true;
  double angle_offset_deg = 0.0;
  float min_range_m = 0.15F;
  float max_range_m = 25.0F;
  bool high_reflection_mode = false;
  bool apply_device_angle_correction = false;
  // Shorter scans (the partial first revolution, fragments around a silence) are dropped.
  std::int64_t min_beams_per_scan = 100;
  // Longest a read blocks: bounds how fast the thread notices a stop request.
  std::int64_t read_timeout_ms = 50;
  // No complete scan for this long -> "lidar silent": the pose is odometry-only and flagged.
  double silence_timeout_s = 0.5;

  friend bool operator==(const LidarConfig&, const LidarConfig&) = default;
};

struct OdometryConfig {
  std::string source = "socketcan";  // "socketcan" or "candump" (a can-utils log file)
  std::string interface = "can0";
  std::string candump_path;
  // A candump file is played at the pace of its stamps ("real-time") or as fast as possible.
  std::string candump_pace = "real-time";
  // Desk replays through a pty: the CLOCK_MONOTONIC instant at which the log's stamp
  // `candump_origin_ns` is due (0: when the first frame is read; -1 origin: the first frame's
  // stamp), so the frames line up with lidar bytes written on the same schedule. Frames are
  // stamped on receipt, like a live bus.
  std::int64_t candump_start_mono_ns = 0;
  std::int64_t candump_origin_ns = -1;
  // Wheel odometry (drivers/can_odom/wheel_odometry.h): Δθ = (Δs_r − Δs_l)/b with b the
  // effective track width (skid-steer bases need a calibrated value larger than the geometric
  // one), per-side scale for the wheel radius, and the speed above which a step is a fault.
  double effective_track_width_m = 0.5;
  double left_scale = 1.0;
  double right_scale = 1.0;
  double max_wheel_speed_mps = 5.0;
  std::int64_t read_timeout_ms = 50;
  // No odometry for this long -> "odometry silent": scans are held, not processed.
  double silence_timeout_s = 0.2;

  friend bool operator==(const OdometryConfig&, const OdometryConfig&) = default;
};

struct SyncConfig {
  // Samples of odometry history the SLAM thread keeps for interpolation (50 Hz: 20 s).
  std::int64_t odometry_ring = 1024;
  // How long a scan may wait for the odometry sample after its stamp.
  double max_odometry_wait_s = 0.3;
  // After that wait: "drop" the scan, or "extrapolate" the odometry from the newest sample.
  std::string late_odometry = "drop";
  // Longest extrapolation accepted for "extrapolate" and for the odometry-rate pose stream.
  double max_extrapolation_s = 0.5;

  friend bool operator==(const SyncConfig&, const SyncConfig&) = default;
};

struct QueueConfig {
  std::int64_t scan_capacity = 4;  // revolutions (16 kB each)
  std::string scan_full = "drop-oldest";
  std::int64_t odometry_capacity = 256;  // samples (5 s at 50 Hz)
  std::string odometry_full = "drop-oldest";

  friend bool operator==(const QueueConfig&, const QueueConfig&) = default;
};

// Where the degeneracy factor a comes from ([doa]); slam/degeneracy_source.h.
struct DoaConfig {
  std::string source = "network";  // "off" (a = 0: GMapping), "hessian" or "network"
  double hessian_threshold = 0.7;
  std::string weights = "/usr/share/doa-slamd/models/doa-agent.doaw";
  std::string engine = "fixed";  // network engine: "float" or "fixed"

  friend bool operator==(const DoaConfig&, const DoaConfig&) = default;
};

struct OutputConfig {
  // Unix stream socket of the pose/status protocol (daemon/README.md).
  std::string socket_path = "/run/doa-slamd/doa-slamd.sock";
  std::int64_t socket_mode = 0660;
  std::int64_t max_clients = 8;
  // Where maps, the trajectory and the status log go (systemd's StateDirectory).
  std::string state_dir = "/var/lib/doa-slamd";
  std::string map_name = "map";     // map.yaml + map-<generation>.pgm in state_dir
  double map_save_period_s = 30.0;  // 0: only on request and at exit
  bool write_trajectory = true;     // trajectory.tum in state_dir at every map save and at exit
  double status_period_s = 1.0;     // status line to the log and to status.log
  bool status_log = false;          // append status lines to state_dir/status.log
  // Odometry-extrapolated pose stream rate (the odometry arrives at 50 Hz).
  double odometry_pose_rate_hz = 50.0;
  // After an unclean stop (crash, kill, power loss: no clean-stop mark), continue from the
  // newest saved map and pose (docs/daemon/runs-and-resume.md). A clean stop starts anew.
  bool resume = true;
  // Run folders kept under state_dir/runs (the oldest are removed at start-up).
  std::int64_t keep_runs = 20;

  friend bool operator==(const OutputConfig&, const OutputConfig&) = default;
};

// Bounds of the control socket (daemon/control_server.h ControlLimits).
struct ControlConfig {
  std::int64_t max_output_bytes = 65536;  // per client; replies beyond it close the client
  std::int64_t commands_per_poll = 16;    // per client per I/O-loop round
  double idle_timeout_s = 300.0;          // unsubscribed client without a command (0: never)
  double save_map_min_interval_s = 5.0;   // save-map requests closer together are refused
  std::int64_t max_pending_saves = 2;     // save-map requests waiting at once

  friend bool operator==(const ControlConfig&, const ControlConfig&) = default;
};

// One thread's scheduling: SCHED_FIFO at `priority` or SCHED_OTHER, optionally pinned.
struct ThreadSettings {
  std::string policy = "other";  // "fifo" or "other"
  std::int64_t priority = 0;     // 1..99 for "fifo", 0 for "other"
  std::int64_t cpu = -1;         // -1: not pinned

  friend bool operator==(const ThreadSettings&, const ThreadSettings&) = default;
};

struct RealtimeConfig {
  bool mlockall = true;
  // Failing to get SCHED_FIFO, the pin or mlockall: "warn" and go on, or "fail" at start-up.
  std::string on_failure = "warn";
  ThreadSettings lidar{"fifo", 80, 1};
  ThreadSettings odometry{"fifo", 75, 1};
  ThreadSettings slam{"fifo", 50, 3};
  ThreadSettings io{"other", 0, 0};

  friend bool operator==(const RealtimeConfig&, const RealtimeConfig&) = default;
};

struct DaemonConfig {
  LidarConfig lidar;
  OdometryConfig odometry;
  SyncConfig sync;
  QueueConfig queues;
  // [slam], [slam.motion], [slam.matcher], [slam.beams], [slam.laser]: read by
  // slam/filter_config_toml.h, so the same file also configures doa-offline --config. Defaults:
  // the operating point (slam/operating_point.h), what the shipped file states.
  slam::FilterConfig filter = slam::OperatingPoint();
  DoaConfig doa;
  OutputConfig output;
  ControlConfig control;
  RealtimeConfig realtime;
  LiveViewConfig liveview;  // [liveview]
  RecordConfig record;      // [record]
  // [daemon]
  std::uint64_t seed = 42;          // the particle filter's seed
  std::string log_level = "info";   // trace, debug, info, warn, error, off
  double watchdog_fraction = 0.5;   // ping at this fraction of WatchdogSec
  double shutdown_timeout_s = 5.0;  // bound on save-and-exit after SIGTERM
};

// Parses TOML text; `source_name` appears in messages ("FILE:LINE: key ...").
Result<DaemonConfig> ParseConfig(const std::string& text, const std::string& source_name);
Result<DaemonConfig> LoadConfig(const std::string& path);
// The same checks on top of an existing configuration: keys present in `text` replace the
// values in `config` (a replay's meta.txt, daemon/replay_meta.h); on error `config` may be
// partly changed.
Status OverlayConfig(const std::string& text, const std::string& source_name, DaemonConfig& config);

}  // namespace doa::daemon
