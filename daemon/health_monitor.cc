#include "daemon/health_monitor.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <utility>
#include <vector>

namespace doa::daemon {

HealthMonitor::HealthMonitor(const HealthMonitorOptions& options, const Health& health,
                             SystemdNotifier& notifier, InputProbe lidar, InputProbe odometry,
                             std::int64_t start_ns)
    : options_(options),
      health_(health),
      notifier_(notifier),
      lidar_(std::move(lidar)),
      odometry_(std::move(odometry)),
      tracker_(options.lidar_silence_timeout_s, options.odometry_silence_timeout_s, start_ns) {}

PoseQuality HealthMonitor::InputQuality() const {
  if (options_.lossless) return PoseQuality::kTracking;
  if (tracker_.lidar_state() == InputState::kSilent) return PoseQuality::kOdometryOnly;
  if (tracker_.odometry_state() == InputState::kSilent) return PoseQuality::kHeld;
  return PoseQuality::kTracking;
}

std::string_view HealthMonitor::OverallState(bool stopping, bool has_scan) const {
  if (stopping) return "stopping";
  if (!has_scan) return "starting";
  if (tracker_.lidar_state() == InputState::kSilent ||
      tracker_.odometry_state() == InputState::kSilent) {
    return "degraded";
  }
  return "running";
}

void HealthMonitor::Track(std::int64_t now_ns, bool stopping, bool has_scan) {
  HealthTracker::Transition transition = tracker_.Update(health_, now_ns);
  // In a lossless replay the readers wait for the SLAM thread: gaps are expected, not faults.
  if (options_.lossless) transition = {};
  if (transition.lidar_changed) {
    switch (tracker_.lidar_state()) {
      case InputState::kSilent: {
        const std::string error = lidar_.last_error();
        spdlog::warn(
            "lidar silent for more than {:.2f} s ({}): publishing the odometry-only pose{}",
            options_.lidar_silence_timeout_s, lidar_.describe(),
            error.empty() ? "" : "; last error: " + error);
        break;
      }
      case InputState::kOk:
        spdlog::info("lidar: scans arriving from {}", lidar_.describe());
        break;
      case InputState::kWaiting:
        break;
    }
  }
  if (transition.odometry_changed) {
    switch (tracker_.odometry_state()) {
      case InputState::kSilent: {
        const std::string error = odometry_.last_error();
        spdlog::warn("odometry silent for more than {:.2f} s ({}): holding scans{}",
                     options_.odometry_silence_timeout_s, odometry_.describe(),
                     error.empty() ? "" : "; last error: " + error);
        break;
      }
      case InputState::kOk:
        spdlog::info("odometry: samples arriving from {}", odometry_.describe());
        break;
      case InputState::kWaiting:
        break;
    }
  }
  if (transition.lidar_changed || transition.odometry_changed) {
    (void)notifier_.SetStatus(fmt::format(
        "{}: lidar {}, odometry {}", OverallState(stopping, has_scan),
        InputStateName(tracker_.lidar_state()), InputStateName(tracker_.odometry_state())));
  }
}

void HealthMonitor::LogReadErrors() {
  const std::uint64_t lidar_errors = health_.lidar.read_errors.Get();
  if (lidar_errors != lidar_errors_logged_) {
    spdlog::warn("lidar: {} read error(s), last: {}", lidar_errors - lidar_errors_logged_,
                 lidar_.last_error());
    lidar_errors_logged_ = lidar_errors;
  }
  const std::uint64_t odometry_errors = health_.odometry.read_errors.Get();
  if (odometry_errors != odometry_errors_logged_) {
    spdlog::warn("odometry: {} read error(s), last: {}", odometry_errors - odometry_errors_logged_,
                 odometry_.last_error());
    odometry_errors_logged_ = odometry_errors;
  }
}

std::string HealthMonitor::StatusLine(std::int64_t now_ns, std::string_view overall_state) const {
  return tracker_.StatusLine(health_, now_ns, overall_state);
}

void HealthMonitor::NotifyStatus(std::string_view overall_state) {
  (void)notifier_.SetStatus(fmt::format(
      "{}: lidar {} {:.1f} Hz, odometry {} {:.1f} Hz, {} updates, a={:.2f}, Neff={:.1f}",
      overall_state, InputStateName(tracker_.lidar_state()), tracker_.lidar_scan_rate_hz(),
      InputStateName(tracker_.odometry_state()), tracker_.odometry_rate_hz(),
      health_.slam.updates.Get(), health_.slam.factor.Get(), health_.slam.neff.Get()));
}

// Pings only while every running thread is making progress: a wedged thread stops the pings
// and systemd restarts the service (WatchdogSec). A reader that ended its stream is done, and a
// lossless replay's readers may legitimately wait on the SLAM thread.
void HealthMonitor::WatchdogTick(bool slam_finished) {
  const std::uint64_t lidar = health_.lidar.heartbeat.Get();
  const std::uint64_t odometry = health_.odometry.heartbeat.Get();
  const std::uint64_t slam = health_.slam.heartbeat.Get();
  std::vector<const char*> stuck;
  if (!options_.lossless && !lidar_.ended() && lidar == lidar_beat_) stuck.push_back("lidar");
  if (!options_.lossless && !odometry_.ended() && odometry == odometry_beat_) {
    stuck.push_back("odometry");
  }
  if (!slam_finished && slam == slam_beat_) stuck.push_back("slam");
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

}  // namespace doa::daemon
