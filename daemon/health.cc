#include "daemon/health.h"

#include <fmt/format.h>

#include "common/monotonic_clock.h"

namespace doa::daemon {
namespace {

InputState StateOf(std::int64_t last_ns, std::int64_t start_ns, std::int64_t silence_ns,
                   std::int64_t now_ns) {
  if (last_ns == 0)
    return now_ns - start_ns > silence_ns ? InputState::kSilent : InputState::kWaiting;
  return now_ns - last_ns > silence_ns ? InputState::kSilent : InputState::kOk;
}

// Age in ms of a wall stamp, -1 when there is none yet.
double AgeMs(std::int64_t last_ns, std::int64_t now_ns) {
  return last_ns == 0 ? -1.0 : static_cast<double>(now_ns - last_ns) * 1e-6;
}

constexpr std::int64_t kRateWindowNs = 1'000'000'000;

}  // namespace

const char* InputStateName(InputState state) {
  switch (state) {
    case InputState::kWaiting:
      return "waiting";
    case InputState::kOk:
      return "ok";
    case InputState::kSilent:
      break;
  }
  return "silent";
}

HealthTracker::HealthTracker(double lidar_silence_s, double odometry_silence_s,
                             std::int64_t start_wall_ns)
    : start_wall_ns_(start_wall_ns),
      lidar_silence_ns_(SecondsToNs(lidar_silence_s)),
      odometry_silence_ns_(SecondsToNs(odometry_silence_s)),
      rate_window_start_ns_(start_wall_ns) {}

HealthTracker::Transition HealthTracker::Update(const Health& health, std::int64_t now_ns) {
  Transition transition;
  const InputState lidar =
      StateOf(health.lidar.last_scan_wall_ns.Get(), start_wall_ns_, lidar_silence_ns_, now_ns);
  const InputState odometry = StateOf(health.odometry.last_sample_wall_ns.Get(), start_wall_ns_,
                                      odometry_silence_ns_, now_ns);
  transition.lidar_changed = lidar != lidar_state_;
  transition.odometry_changed = odometry != odometry_state_;
  lidar_state_ = lidar;
  odometry_state_ = odometry;

  const std::int64_t elapsed_ns = now_ns - rate_window_start_ns_;
  if (elapsed_ns >= kRateWindowNs) {
    const double elapsed_s = NsToSeconds(elapsed_ns);
    const std::uint64_t scans = health.lidar.scans.Get();
    const std::uint64_t samples = health.odometry.samples.Get();
    const std::uint64_t updates = health.slam.updates.Get();
    lidar_rate_hz_ = static_cast<double>(scans - scans_at_start_) / elapsed_s;
    odometry_rate_hz_ = static_cast<double>(samples - samples_at_start_) / elapsed_s;
    update_rate_hz_ = static_cast<double>(updates - updates_at_start_) / elapsed_s;
    scans_at_start_ = scans;
    samples_at_start_ = samples;
    updates_at_start_ = updates;
    rate_window_start_ns_ = now_ns;
  }
  return transition;
}

std::string HealthTracker::StatusLine(const Health& h, std::int64_t now_ns,
                                      std::string_view overall_state) const {
  const LidarHealth& l = h.lidar;
  const OdometryHealth& o = h.odometry;
  const SlamHealth& s = h.slam;
  return fmt::format(
      "status state={} "
      "lidar={} lidar_hz={:.2f} lidar_age_ms={:.1f} lidar_bytes={} lidar_scans={} "
      "lidar_parse_errors={} lidar_discarded_bytes={} short_scans={} lidar_gaps={} "
      "lidar_restamped={} lidar_restamp_max_ms={:.1f} lidar_read_errors={} "
      "scan_drops={} "
      "odometry={} odometry_hz={:.2f} odometry_age_ms={:.1f} can_frames={} odometry_samples={} "
      "can_decode_errors={} odometry_rejected={} can_read_errors={} odometry_drops={} "
      "slam_scans={} slam_updates={} update_hz={:.2f} resamples={} dropped_late={} "
      "dropped_too_old={} extrapolated={} held_scans={} factor={:.4f} neff={:.3f} "
      "update_ms={:.2f} update_ms_max={:.2f} slam_age_ms={:.1f}",
      overall_state, InputStateName(lidar_state_), lidar_rate_hz_,
      AgeMs(l.last_scan_wall_ns.Get(), now_ns), l.bytes.Get(), l.scans.Get(), l.parse_errors.Get(),
      l.discarded_bytes.Get(), l.short_scans.Get(), l.gaps.Get(), l.restamped.Get(),
      static_cast<double>(l.restamp_max_ns.Get()) * 1e-6, l.read_errors.Get(), l.scan_drops.Get(),
      InputStateName(odometry_state_), odometry_rate_hz_,
      AgeMs(o.last_sample_wall_ns.Get(), now_ns), o.frames.Get(), o.samples.Get(),
      o.decode_errors.Get(), o.rejected.Get(), o.read_errors.Get(), o.sample_drops.Get(),
      s.scans_processed.Get(), s.updates.Get(), update_rate_hz_, s.resamples.Get(),
      s.dropped_late.Get(), s.dropped_too_old.Get(), s.extrapolated.Get(), s.held_scans.Get(),
      s.factor.Get(), s.neff.Get(), s.update_ms.Get(), s.update_ms_max.Get(),
      AgeMs(s.last_update_wall_ns.Get(), now_ns));
}

}  // namespace doa::daemon
