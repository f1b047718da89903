// A simulation scenario: a world, a route with its speed profile, the sensor models with their
// noise and systematic errors, the label threshold, named regions and a seed. Scenario files are
// TOML (sim/README.md, "Scenario files"); every key is checked and unknown keys are rejected with
// their line number, so a typo never silently falls back to a default.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/result.h"
#include "sim/degeneracy_label.h"
#include "sim/lidar_model.h"
#include "sim/odometry_model.h"
#include "sim/route.h"
#include "sim/world.h"

namespace doa::sim {

// A named axis-aligned rectangle, e.g. "the middle of the corridor" for tests and reports.
struct Region {
  std::string name;
  Vec2 min;
  Vec2 max;
  // Optional expectation for tests: "degenerate", "non-degenerate" or empty.
  std::string expect;
  bool Contains(double x_m, double y_m) const {
    return x_m >= min.x && x_m <= max.x && y_m >= min.y && y_m <= max.y;
  }
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source_path;  // the scenario file ("" when built in code)
  std::string world_path;
  World world;
  RouteSpec route;
  LidarConfig lidar;
  OdometryConfig odometry;
  LabelConfig labels;
  std::vector<Region> regions;
  std::uint64_t seed = 1;
  // Simulator time 0 on the replay's clock (seconds): candump and TUM stamps are origin + t.
  double time_origin_s = 1'700'000'000.0;
};

// Parses scenario TOML; `path` names the file in messages and anchors a relative world path.
Result<Scenario> ParseScenario(const std::string& text, const std::string& path);
Result<Scenario> LoadScenarioFile(const std::string& path);
// NAME (a file in the scenario directory, without .toml) or a path to a .toml file.
Result<Scenario> LoadScenario(const std::string& name_or_path);
// The scenario directory: $DOA_SCENARIO_DIR if set, else the source tree's sim/scenarios.
std::string ScenarioDirectory();
// Names of the scenarios in ScenarioDirectory(), sorted.
std::vector<std::string> ListScenarios();

}  // namespace doa::sim
