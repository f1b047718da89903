#include "tools/agent-eval/seed_summary.h"

#include <fmt/format.h>

#include <algorithm>

namespace doa::agent_eval {

std::vector<SeedSummary> SummariseOverSeeds(const std::vector<MethodResult>& results) {
  std::vector<std::pair<std::string, std::string>> keys;  // (scenario, method)
  for (const MethodResult& r : results) {
    if (r.method == "off") continue;
    const std::pair<std::string, std::string> k{r.scenario, r.method};
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  }
  std::vector<SeedSummary> rows;
  for (const auto& [scenario, method] : keys) {
    SeedSummary row;
    row.scenario = scenario;
    row.method = method;
    double sum_ate = 0.0, sum_off = 0.0, sum_detection = 0.0;
    for (const MethodResult& r : results) {
      if (r.scenario != scenario || r.method != method) continue;
      const MethodResult* off = FindResult(results, scenario, r.seed, "off");
      if (off == nullptr || off->ate_rmse_m <= 0.0) continue;
      const double change = 100.0 * (r.ate_rmse_m / off->ate_rmse_m - 1.0);
      row.min_change_percent = row.seeds == 0 ? change : std::min(row.min_change_percent, change);
      row.max_change_percent = row.seeds == 0 ? change : std::max(row.max_change_percent, change);
      row.worst_ate_m = row.seeds == 0 ? r.ate_rmse_m : std::max(row.worst_ate_m, r.ate_rmse_m);
      if (const MethodResult* odometry = FindResult(results, scenario, r.seed, "odometry")) {
        ++row.seeds_with_odometry;
        if (r.ate_rmse_m < odometry->ate_rmse_m) ++row.seeds_below_odometry;
      }
      sum_ate += r.ate_rmse_m;
      sum_off += off->ate_rmse_m;
      sum_detection += r.detection_ratio;
      ++row.seeds;
    }
    if (row.seeds == 0) continue;
    const double n = static_cast<double>(row.seeds);
    row.mean_ate_m = sum_ate / n;
    row.off_mean_ate_m = sum_off / n;
    row.mean_change_percent = 100.0 * (sum_ate / sum_off - 1.0);
    row.mean_detection = sum_detection / n;
    rows.push_back(row);
  }
  return rows;
}

std::string FormatSeedSummary(const std::vector<SeedSummary>& rows) {
  const bool several =
      std::any_of(rows.begin(), rows.end(), [](const SeedSummary& r) { return r.seeds >= 2; });
  if (!several) return {};
  std::string out =
      "Over the seeds: mean ATE and the worst seed's, the change of the mean against off's mean "
      "ATE on the same seeds, the best and worst single seed's change, the seeds whose ATE is "
      "below odometry's, mean detection\n\n"
      "| scenario | method | seeds | mean ATE | worst ATE | off mean ATE | change of mean | "
      "best seed | worst seed | below odometry | mean detect |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const SeedSummary& r : rows) {
    const std::string detection =
        DecidesDegeneracy(r.method) ? fmt::format("{:.3f}", r.mean_detection) : std::string("–");
    const std::string below =
        r.seeds_with_odometry > 0 && r.method != "odometry"
            ? fmt::format("{} / {}", r.seeds_below_odometry, r.seeds_with_odometry)
            : std::string("–");
    out += fmt::format(
        "| {} | {} | {} | {:.3f} | {:.3f} | {:.3f} | {:+.1f} % | {:+.1f} % | {:+.1f} % | {} | {} "
        "|\n",
        r.scenario, r.method, r.seeds, r.mean_ate_m, r.worst_ate_m, r.off_mean_ate_m,
        r.mean_change_percent, r.min_change_percent, r.max_change_percent, below, detection);
  }
  return out;
}

}  // namespace doa::agent_eval
