// The I/O thread's watch over the other threads (daemon/README.md, "Health"): the inputs'
// states from their counters (a silent lidar or odometry is logged and told to systemd), the
// pose quality they imply, the read errors logged as they grow, and the systemd watchdog ping,
// withheld while a running thread makes no progress.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "daemon/control_protocol.h"
#include "daemon/health.h"
#include "daemon/sd_notify.h"

namespace doa::daemon {

// What the monitor reads of an input's thread (its reader's Describe, LastError, ended).
struct InputProbe {
  std::function<std::string()> describe;
  std::function<std::string()> last_error;
  std::function<bool()> ended;
};

struct HealthMonitorOptions {
  double lidar_silence_timeout_s = 1.0;
  double odometry_silence_timeout_s = 1.0;
  // A lossless replay: the readers wait for the SLAM thread, so gaps are no fault.
  bool lossless = false;
};

class HealthMonitor {
 public:
  HealthMonitor(const HealthMonitorOptions& options, const Health& health,
                SystemdNotifier& notifier, InputProbe lidar, InputProbe odometry,
                std::int64_t start_ns);

  // The input states at `now_ns`; a change is logged and sent to systemd as the status.
  // `stopping` and `has_scan` are what OverallState needs.
  void Track(std::int64_t now_ns, bool stopping, bool has_scan);
  // "starting" (no scan pose yet), "running", "degraded" (an input silent) or "stopping".
  std::string_view OverallState(bool stopping, bool has_scan) const;
  // The pose quality once a scan pose exists: tracking, odometry-only (lidar silent) or held
  // (odometry silent); always tracking in a lossless replay.
  PoseQuality InputQuality() const;

  // Logs the read errors counted since the last call.
  void LogReadErrors();
  // The tracker's part of the `status` line.
  std::string StatusLine(std::int64_t now_ns, std::string_view overall_state) const;
  // The one-line summary systemd shows (rates, updates, a, Neff).
  void NotifyStatus(std::string_view overall_state);
  // Pings the systemd watchdog if every running thread made progress since the last call.
  void WatchdogTick(bool slam_finished);
  bool watchdog_withheld() const { return watchdog_withheld_; }

 private:
  HealthMonitorOptions options_;
  const Health& health_;
  SystemdNotifier& notifier_;
  InputProbe lidar_;
  InputProbe odometry_;
  HealthTracker tracker_;
  // Watchdog: heartbeats at the last ping.
  std::uint64_t lidar_beat_ = 0;
  std::uint64_t odometry_beat_ = 0;
  std::uint64_t slam_beat_ = 0;
  bool watchdog_withheld_ = false;
  // Error counters already logged.
  std::uint64_t lidar_errors_logged_ = 0;
  std::uint64_t odometry_errors_logged_ = 0;
};

}  // namespace doa::daemon
