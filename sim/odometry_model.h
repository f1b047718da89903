// The simulated wheel odometry of a differential-drive (AgileX-style) base: true wheel travel
// from the route, corrupted by systematic errors (wheel scale, effective track width) and wheel
// slip, reported as the base reports it (/work/shared/protocols/agilex-can-odometry.md):
// cumulative odometers in mm (0x311) and velocities (0x221) every 20 ms, system state (0x211)
// every 100 ms, each stamped on arrival at the host.
#pragma once

#include <cstdint>
#include <random>

#include "sim/route.h"

namespace doa::sim {

struct OdometryConfig {
  // The effective track width the host's integrator is configured with (meta.txt records it).
  double track_width_m = 0.50;
  // True effective track = track_width_m · (1 + track_width_error): a skid-steer base whose
  // calibration is off turns more (or less) than its odometry says.
  double track_width_error = 0.0;
  // Reported / true wheel travel − 1 (e.g. a worn tyre of smaller radius reads long).
  double left_scale_error = 0.0;
  double right_scale_error = 0.0;
  // Wheel slip: each 20 ms increment of each wheel gets Gaussian relative noise of this σ.
  double slip_sigma = 0.0;
  double rate_hz = 50.0;        // 0x311 and 0x221
  double state_rate_hz = 10.0;  // 0x211
  // Odometer values at power-up (cumulative since then; non-zero exercises wrap handling).
  std::int32_t initial_left_mm = 0;
  std::int32_t initial_right_mm = 0;
  // Bus + driver delay from sampling to the host's receive stamp; jitter is Gaussian σ.
  double latency_s = 0.0003;
  double latency_jitter_s = 0.00005;
  double battery_voltage_v = 25.2;
};

// What the base reports at one sampling instant (one 0x311 + one 0x221 frame).
struct OdometryReport {
  std::uint64_t index = 0;
  double sample_s = 0.0;              // base sampling time
  double odometer_stamp_s = 0.0;      // arrival of the 0x311 frame
  double velocity_stamp_s = 0.0;      // arrival of the 0x221 frame (sent first)
  std::int32_t left_odometer_mm = 0;  // cumulative, wraps modulo 2³²
  std::int32_t right_odometer_mm = 0;
  double linear_velocity_mps = 0.0;  // the base's own estimate from its encoders
  double angular_velocity_radps = 0.0;
  bool has_state = false;  // a 0x211 frame follows at state_stamp_s
  double state_stamp_s = 0.0;
  std::uint8_t state_counter = 0;
  double battery_voltage_v = 0.0;
};

class OdometrySimulator {
 public:
  OdometrySimulator(const OdometryConfig& config, const Route& route, std::uint64_t seed);

  void NextReport(OdometryReport& report);
  // Sampling time of report `index`.
  double SampleTimeS(std::uint64_t index) const {
    return static_cast<double>(index) / config_.rate_hz;
  }
  const OdometryConfig& config() const { return config_; }

 private:
  double Stamp(double sample_s, double extra_s);

  OdometryConfig config_;
  const Route& route_;
  std::mt19937_64 slip_prng_;
  std::mt19937_64 timing_prng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  std::uint64_t next_index_ = 0;
  std::uint64_t state_every_ = 5;
  std::uint8_t state_counter_ = 0;
  double previous_distance_m_ = 0.0;
  double previous_turned_rad_ = 0.0;
  // Reported cumulative wheel travel, metres (kept in double; odometers are its floor in mm).
  double left_reported_m_ = 0.0;
  double right_reported_m_ = 0.0;
  double last_stamp_s_ = 0.0;
};

}  // namespace doa::sim
