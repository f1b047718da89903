// A tiny feature-rich scenario for the trainer's tests: an 8 m × 5 m room with two boxes and a
// pillar, a lidar with 150 points per revolution and a 3 m route, written into a fresh folder.
// Fast enough that a few PPO iterations run in seconds.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace doa::train::testing {

inline std::string WriteTinyScenario(const std::string& tag) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("doa-train-test-" + tag + "-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "tiny.world") << "# tiny test room\n"
                                       "polygon 0 0 8 0 8 5 0 5\n"
                                       "box 2.5 3.8 1.0 0.6\n"
                                       "box 5.5 1.0 0.8 0.8 30\n"
                                       "circle 6.5 3.5 0.2\n";
  std::ofstream(dir / "tiny.toml") << "name = \"tiny\"\n"
                                      "description = \"trainer test room\"\n"
                                      "world = \"tiny.world\"\n"
                                      "seed = 5\n"
                                      "[route]\n"
                                      "waypoints = [[1.0, 2.0], [4.0, 2.0]]\n"
                                      "start_dwell_s = 0.3\n"
                                      "end_dwell_s = 0.2\n"
                                      "[lidar]\n"
                                      "points_per_second = 1800\n"
                                      "[evaluation]\n"
                                      "beam_step = 1\n";
  return (dir / "tiny.toml").string();
}

// A tiny degenerate scenario: a smooth 1.6 m × 20 m corridor walked for 3 m along its axis
// (the simulator labels its revolutions degenerate). Same lidar as the room.
inline std::string WriteTinyCorridor(const std::string& tag) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("doa-train-test-" + tag + "-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "corridor.world") << "# tiny smooth corridor\n"
                                           "polygon 0 0 20 0 20 1.6 0 1.6\n";
  std::ofstream(dir / "corridor.toml") << "name = \"tiny-corridor\"\n"
                                          "description = \"trainer test corridor\"\n"
                                          "world = \"corridor.world\"\n"
                                          "seed = 6\n"
                                          "[route]\n"
                                          "waypoints = [[8.0, 0.8], [11.0, 0.8]]\n"
                                          "start_dwell_s = 0.3\n"
                                          "end_dwell_s = 0.2\n"
                                          "[lidar]\n"
                                          "points_per_second = 1800\n"
                                          "[evaluation]\n"
                                          "beam_step = 1\n";
  return (dir / "corridor.toml").string();
}

}  // namespace doa::train::testing
