// `doa-train reward-check`: does the reward carry information about a? Runs the same episodes
// (same sensor noise, same particle streams) with constant actions and prints every reward term
// per action, so a term that does not move with a is visible before any training is spent on it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/result.h"
#include "nn/train/environment.h"

namespace doa::train {

struct RewardCheckOptions {
  std::vector<std::string> scenarios;
  std::vector<double> actions = {0.0, 0.5, 0.9};
  int episodes = 2;  // per scenario, at evenly spaced route offsets
  std::uint64_t seed = 7;
  EnvironmentOptions environment;  // scenario is overridden per row
};

struct RewardCheckRow {
  std::string scenario;
  double a = 0.0;
  int steps = 0;
  double total = 0.0, covariance = 0.0, score = 0.0, neff = 0.0, smoothness = 0.0, gain = 0.0,
         action = 0.0, error = 0.0, regret = 0.0;
  double error_gain_mm = 0.0;   // mean Δ per step
  double regret_mm = 0.0;       // mean ρ per step (the regret term's argument)
  double final_error_m = 0.0;   // mean over episodes of the last step's chosen-cloud error
  double fused_fraction = 0.0;  // particles that took p_c
  double degenerate_fraction = 0.0;
  double ms_per_step = 0.0;
};

Result<std::vector<RewardCheckRow>> RunRewardCheck(const RewardCheckOptions& options);
std::string FormatRewardCheck(const std::vector<RewardCheckRow>& rows);

}  // namespace doa::train
