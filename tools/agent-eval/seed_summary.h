// The evaluation over several simulator seeds. A scenario's ATE is chaotic in the seed: on the
// office the same agent measured −42 % … +20 % against GMapping on six seeds
// (docs/experiments/2026-12-22-training-eight-seeds-long-stage2.md), so a target judged on one seed
// judges the seed. The summary pools the seeds: the change of the mean ATE against `off`'s mean ATE
// over the same seeds, and the per-seed range beside it.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "tools/agent-eval/method_result.h"

namespace doa::agent_eval {

struct SeedSummary {
  std::string scenario;
  std::string method;
  std::size_t seeds = 0;  // seeds with both this method and `off`
  double mean_ate_m = 0.0;
  double off_mean_ate_m = 0.0;
  double mean_change_percent = 0.0;  // 100 · (mean ATE / off's mean ATE − 1)
  double min_change_percent = 0.0;   // best single seed
  double max_change_percent = 0.0;   // worst single seed
  double worst_ate_m = 0.0;          // the largest single-seed ATE
  double mean_detection = 0.0;
  // Seeds with an `odometry` result, and of those the seeds where this method's ATE is below
  // it (issue 21: in the featureless corridor the filter must beat the wheels on every seed).
  std::size_t seeds_with_odometry = 0;
  std::size_t seeds_below_odometry = 0;
};

// One row per (scenario, method other than off), in order of appearance; only scenarios with
// `off` on at least one seed. Seeds where either run is missing are left out of both means.
std::vector<SeedSummary> SummariseOverSeeds(const std::vector<MethodResult>& results);

// Markdown table of the rows; empty when no scenario has two or more seeds.
std::string FormatSeedSummary(const std::vector<SeedSummary>& rows);

}  // namespace doa::agent_eval
