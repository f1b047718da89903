#include "sim/odometry_model.h"

#include <algorithm>
#include <cmath>

#include "sim/lidar_model.h"

namespace doa::sim {
namespace {

// One CAN 2.0 frame with 8 data bytes is about 111 bits plus stuffing: ~0.25 ms at 500 kbit/s.
constexpr double kFrameTime_s = 0.00025;

std::int32_t WrapToInt32(double mm) {
  // Odometers are cumulative int32 counters: keep the low 32 bits of the floor, as the base does.
  const auto wide = static_cast<std::int64_t>(std::floor(mm));
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(static_cast<std::uint64_t>(wide)));
}

}  // namespace

OdometrySimulator::OdometrySimulator(const OdometryConfig& config, const Route& route,
                                     std::uint64_t seed)
    : config_(config),
      route_(route),
      slip_prng_(DeriveSeed(seed, 3)),
      timing_prng_(DeriveSeed(seed, 4)) {
  state_every_ = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::lround(config_.rate_hz / config_.state_rate_hz)));
  left_reported_m_ = config_.initial_left_mm * 1e-3;
  right_reported_m_ = config_.initial_right_mm * 1e-3;
}

double OdometrySimulator::Stamp(double sample_s, double extra_s) {
  const double jitter_s = config_.latency_jitter_s * unit_normal_(timing_prng_);
  const double stamp = sample_s + extra_s + std::max(0.0, config_.latency_s + jitter_s);
  // Frames arrive in bus order: never before the previous one.
  last_stamp_s_ = std::max(stamp, last_stamp_s_);
  return last_stamp_s_;
}

void OdometrySimulator::NextReport(OdometryReport& report) {
  const std::uint64_t k = next_index_++;
  const double t_s = SampleTimeS(k);
  const KinematicState state = route_.StateAt(t_s);
  // Exact true wheel travel since the last sample: Δs ∓ Δθ·b_true/2 (route integrals).
  const double ds = state.distance_m - previous_distance_m_;
  const double dtheta = state.turned_rad - previous_turned_rad_;
  previous_distance_m_ = state.distance_m;
  previous_turned_rad_ = state.turned_rad;
  const double true_track_m = config_.track_width_m * (1.0 + config_.track_width_error);
  const double left_true_m = ds - 0.5 * dtheta * true_track_m;
  const double right_true_m = ds + 0.5 * dtheta * true_track_m;
  const double left_slip = config_.slip_sigma * unit_normal_(slip_prng_);
  const double right_slip = config_.slip_sigma * unit_normal_(slip_prng_);
  const double left_m = left_true_m * (1.0 + config_.left_scale_error) * (1.0 + left_slip);
  const double right_m = right_true_m * (1.0 + config_.right_scale_error) * (1.0 + right_slip);
  left_reported_m_ += left_m;
  right_reported_m_ += right_m;

  report.index = k;
  report.sample_s = t_s;
  // The base estimates its velocities from the same encoder increments and nominal track.
  const double dt_s = 1.0 / config_.rate_hz;
  report.linear_velocity_mps = k == 0 ? 0.0 : 0.5 * (left_m + right_m) / dt_s;
  report.angular_velocity_radps = k == 0 ? 0.0 : (right_m - left_m) / config_.track_width_m / dt_s;
  report.left_odometer_mm = WrapToInt32(left_reported_m_ * 1000.0);
  report.right_odometer_mm = WrapToInt32(right_reported_m_ * 1000.0);
  // Bus order each period: 0x221, then 0x311, then (every state_every_-th period) 0x211.
  report.velocity_stamp_s = Stamp(t_s, kFrameTime_s);
  report.odometer_stamp_s = Stamp(t_s, 2.0 * kFrameTime_s);
  report.has_state = k % state_every_ == 0;
  if (report.has_state) {
    report.state_stamp_s = Stamp(t_s, 3.0 * kFrameTime_s);
    report.state_counter = state_counter_++;
    report.battery_voltage_v = config_.battery_voltage_v;
  }
}

}  // namespace doa::sim
