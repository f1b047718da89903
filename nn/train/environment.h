// The PPO environment (paper Section IV's MDP): a simulated scenario driven through our particle
// filter with the fusion step. One step = one filter update: the state is the normalised
// (p_u, p_z) tokens of the previous and the current update (nn/engine/normalize.h, the same
// BuildToken the engine uses on the robot), the action is a ∈ [0, 1] for the pending update,
// and the reward is nn/train/reward.h computed from what CompleteUpdate(a) did.
// An episode drives a piece of the scenario's route (nn/train/episode_route.h) from an empty map
// for at most `episode_steps` updates. No libtorch here; deterministic for an EpisodeSpec.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/result.h"
#include "nn/engine/calibrate.h"
#include "nn/engine/normalize.h"
#include "nn/train/reward.h"
#include "sim/scenario.h"
#include "slam/filter_config.h"
#include "slam/operating_point.h"

namespace doa::train {

// How the filter runs in training and in the evaluation table: the operating point (the [slam]
// tables of config/doa-slamd.toml, slam/operating_point.h: what the robot runs) with the
// scenario's lidar mount, 30 particles, no trajectory history.
slam::FilterConfig SimulationFilterConfig(const sim::Scenario& scenario,
                                          const slam::FilterConfig& operating_point);

struct EnvironmentOptions {
  std::string scenario;                                // a name in sim/scenarios or a .toml path
  slam::FilterConfig filter = slam::OperatingPoint();  // the operating point
  RewardConfig reward;
  int episode_steps = 200;               // the paper's 200 time steps
  nn::InputNormalization normalization;  // nn/engine/normalize.h; written into the exported file
};

struct EpisodeSpec {
  std::uint64_t sim_seed = 1;     // sensor noise of this episode
  std::uint64_t filter_seed = 1;  // the filter's particle streams
  double start_m = 0.0;           // where on the route's polyline the episode starts
};

struct StepResult {
  RewardTerms reward;
  double applied_a = 0.0;
  bool degenerate = false;  // ground-truth label of the update's revolution
  bool resampled = false;
  double neff = 0.0;
  std::uint32_t fused_chosen = 0;
  bool done = false;  // episode over: no further step
  // Observation() holds the next state: always when !done, and when the step limit (not the
  // route's end) finished the episode, so PPO can bootstrap the truncated return.
  bool has_next_observation = false;
};

class Environment {
 public:
  static Result<std::unique_ptr<Environment>> Create(const EnvironmentOptions& options);
  ~Environment();
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;

  // Starts an episode and runs the filter to its first pending update. An error when the route
  // piece cannot be planned or the simulator ends before any update.
  Status Reset(const EpisodeSpec& spec);
  // The state for the pending update: tokens of the previous and the current update (on the
  // first update of an episode the current token stands in for the previous one, as on the
  // robot).
  const nn::TokenPair& Observation() const;
  // Applies a to the pending update and runs to the next one.
  StepResult Step(double a);

  int steps() const;
  double route_length_m() const;  // the whole scenario route's polyline
  // Route metres one episode needs, from the update threshold and episode_steps (+ margin).
  double EpisodeLength_m() const;
  const sim::Scenario& scenario() const;
  const EnvironmentOptions& options() const;

 private:
  struct Impl;
  explicit Environment(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace doa::train
