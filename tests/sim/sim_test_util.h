// Small scenarios for the simulator tests: a shipped scenario with its route cut short, so a
// test simulates seconds, not minutes (the CI budget is < 60 s under qemu-aarch64).
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sim/scenario.h"

namespace doa::sim::testing {

inline Scenario ShortScenario(const std::string& name, std::vector<Vec2> waypoints,
                              double dwell_s = 0.5) {
  auto scenario = LoadScenario(name);
  EXPECT_TRUE(scenario.ok()) << scenario.error().message;
  Scenario s = *scenario;
  s.route.waypoints = std::move(waypoints);
  s.route.start_yaw_rad.reset();
  s.route.final_yaw_rad.reset();
  s.route.laps = 1;
  s.route.start_dwell_s = dwell_s;
  s.route.end_dwell_s = dwell_s;
  return s;
}

// Every noise source and systematic error off.
inline void MakeNoiseFree(Scenario& s) {
  s.lidar.range_noise_m = 0.0;
  s.lidar.range_noise_per_m = 0.0;
  s.lidar.dropout_probability = 0.0;
  s.lidar.latency_jitter_s = 0.0;
  s.odometry.left_scale_error = 0.0;
  s.odometry.right_scale_error = 0.0;
  s.odometry.track_width_error = 0.0;
  s.odometry.slip_sigma = 0.0;
  s.odometry.latency_jitter_s = 0.0;
}

}  // namespace doa::sim::testing
