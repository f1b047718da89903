// The benchmarks' scene: the synthetic room of the slam tests seen by an M10P-like lidar
// (1667 beams over 360°, 25 m, 1 cm noise) along a loop, and a filter warmed up on it.
#pragma once

#include <memory>
#include <random>
#include <vector>

#include "slam/operating_point.h"
#include "slam/particle_filter.h"
#include "tests/support/synthetic_world.h"

namespace doa::slam::bench {

inline constexpr int kM10pBeams = 1667;

struct Scene {
  std::vector<Pose2D> poses;
  std::vector<LaserScan> scans;
};

// `count` poses on an ellipse through the room, 5 cm and ~1.5° apart (dense updates).
inline Scene MakeScene(int count) {
  Scene scene;
  std::mt19937 prng(42);
  const auto world = testing::RoomWorld();
  for (int i = 0; i < count; ++i) {
    const double t = 0.02 * i;
    const Pose2D pose{2.5 * std::cos(t), 1.2 * std::sin(t) - 1.2, t + 1.5707963};
    scene.poses.push_back(pose);
    LaserScan scan = testing::MakeScan(world, pose, kM10pBeams, 2.0 * std::numbers::pi, 0.01, &prng,
                                       static_cast<std::int64_t>(i) * 170'000'000);
    scan.max_range_m = 25.0F;
    scene.scans.push_back(scan);
  }
  return scene;
}

// The settings measured: 30 particles, updates on every reading of the scene; the operating
// point's beam selection (slam/beam_selection.h), or GMapping's every beam.
inline FilterConfig M10pConfig(bool beam_selection) {
  FilterConfig c;
  c.particles = 30;
  c.linear_update_m = 0.0;
  c.angular_update_rad = 0.0;
  if (beam_selection) c.beams = OperatingPoint().beams;
  return c;
}

}  // namespace doa::slam::bench
