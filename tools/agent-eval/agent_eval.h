// The evaluation table of the DOA agent (issue 7): every degeneracy source through the same
// filter on the evaluation scenarios, which training never saw. Per scenario and seed the
// simulator runs once (frames kept in memory), then each method runs the filter over the same
// frames: ATE RMSE and max |x|, |y| with a shared start (tools/eval/ate_metric.h), and the
// detection success ratio, a > 0.75 against the ground-truth labels (tools/eval/
// detection_metric.h). The filter settings are the trainer's (nn/train/environment.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/result.h"
#include "nn/train/environment.h"
#include "slam/filter_config.h"
#include "slam/operating_point.h"
#include "tools/agent-eval/method_result.h"

namespace doa::agent_eval {

// odometry | along-track | off | hessian | network | network-fixed | oracle. The first two are
// baselines without the filter: the wheel odometry alone, and the along-track limit (the
// odometry's position error along the ground-truth path's direction only: what the best fusion
// in a featureless corridor could reach, the scan fixing the lateral position and the heading).
std::vector<std::string> AllMethods();
bool IsFilterMethod(const std::string& method);

struct EvalOptions {
  std::vector<std::string> scenarios;
  // Simulator seeds per scenario; 0 means the scenario's own seed.
  std::vector<std::uint64_t> seeds = {0};
  std::vector<std::string> methods = AllMethods();
  std::string weights_path;  // for network / network-fixed
  // The filter's operating point (the [slam] tables of config/doa-slamd.toml by default); the
  // scenario supplies the lidar mount.
  slam::FilterConfig filter = slam::OperatingPoint();
  std::uint64_t filter_seed = 42;
  double detection_threshold = 0.75;
  double oracle_factor = 0.9;
  std::optional<slam::FusionMode> fusion;  // unset: the filter configuration's
  // FilterConfig::fusion_score_tolerance; negative = the filter's default (what the robot runs).
  double fusion_score_tolerance = -1.0;
  int threads = 2;  // methods of one scenario run in parallel
  bool progress = true;
};

Result<std::vector<MethodResult>> RunEvaluation(const EvalOptions& options);

// Markdown: one table per seed with the methods as column groups, then the reductions
// relative to `off`, then (several seeds) the summary over seeds (seed_summary.h); and a CSV
// with one row per result.
std::string FormatTables(const std::vector<MethodResult>& results);
std::string FormatCsv(const std::vector<MethodResult>& results);

}  // namespace doa::agent_eval
