// A tiny feature-rich scenario for the trainer's tests: an 8 m × 5 m room with two boxes and a
// pillar, a lidar with 150 points per revolution and a 3 m route, written into a fresh folder.
// Fast enough that a few PPO iterations run in seconds.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace doa::train::testing {

// Writes STEM.world and STEM.toml into a fresh folder for the test TAG: the given world, the
// scenario's name/description/seed lines and its route, and the lidar (150 points per revolution)
// and evaluation hint every tiny scene shares.
inline std::string WriteTinyScene(const std::string& tag, const std::string& stem,
                                  const std::string& world_text, const std::string& identity_toml,
                                  const std::string& waypoints) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("doa-train-test-" + tag + "-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / (stem + ".world")) << world_text;
  std::ofstream(dir / (stem + ".toml")) << identity_toml << "world = \"" << stem << ".world\"\n"
                                        << "[route]\n"
                                        << "waypoints = " << waypoints << "\n"
                                        << "start_dwell_s = 0.3\n"
                                           "end_dwell_s = 0.2\n"
                                           "[lidar]\n"
                                           "points_per_second = 1800\n";
  return (dir / (stem + ".toml")).string();
}

inline std::string WriteTinyScenario(const std::string& tag) {
  return WriteTinyScene(tag, "tiny",
                        "# tiny test room\n"
                        "polygon 0 0 8 0 8 5 0 5\n"
                        "box 2.5 3.8 1.0 0.6\n"
                        "box 5.5 1.0 0.8 0.8 30\n"
                        "circle 6.5 3.5 0.2\n",
                        "name = \"tiny\"\ndescription = \"trainer test room\"\nseed = 5\n",
                        "[[1.0, 2.0], [4.0, 2.0]]");
}

// A tiny degenerate scenario: a smooth 1.6 m × 20 m corridor walked for 3 m along its axis
// (the simulator labels its revolutions degenerate). Same lidar as the room.
inline std::string WriteTinyCorridor(const std::string& tag) {
  return WriteTinyScene(
      tag, "corridor",
      "# tiny smooth corridor\n"
      "polygon 0 0 20 0 20 1.6 0 1.6\n",
      "name = \"tiny-corridor\"\ndescription = \"trainer test corridor\"\nseed = 6\n",
      "[[8.0, 0.8], [11.0, 0.8]]");
}

}  // namespace doa::train::testing
