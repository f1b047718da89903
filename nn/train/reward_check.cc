#include "nn/train/reward_check.h"

#include <fmt/format.h>

#include "common/monotonic_clock.h"
#include "nn/doa_network.h"

namespace doa::train {

Result<std::vector<RewardCheckRow>> RunRewardCheck(const RewardCheckOptions& options) {
  std::vector<RewardCheckRow> rows;
  for (const std::string& name : options.scenarios) {
    EnvironmentOptions env_options = options.environment;
    env_options.scenario = name;
    Result<std::unique_ptr<Environment>> env_or = Environment::Create(env_options);
    if (!env_or) return env_or.error();
    Environment& env = **env_or;
    const double usable_m = env.route_length_m() - env.EpisodeLength_m();
    for (const double a : options.actions) {
      RewardCheckRow row;
      row.scenario = env.scenario().name;
      row.a = a;
      const std::int64_t t0 = MonotonicNowNs();
      for (int e = 0; e < options.episodes; ++e) {
        EpisodeSpec spec;
        spec.sim_seed = options.seed + static_cast<std::uint64_t>(e);
        spec.filter_seed = 1000 + options.seed + static_cast<std::uint64_t>(e);
        spec.start_m = usable_m > 0.0 ? usable_m * (e + 0.5) / options.episodes : 0.0;
        if (Status s = env.Reset(spec); !s.ok()) return s.error();
        StepResult step;
        do {
          step = env.Step(a);
          const RewardTerms& r = step.reward;
          row.total += r.total;
          row.covariance += r.covariance;
          row.score += r.score;
          row.neff += r.neff;
          row.smoothness += r.smoothness;
          row.gain += r.gain;
          row.action += r.action;
          row.error += r.error;
          row.regret += r.regret;
          row.regret_mm += 1e3 * r.regret_m;
          row.error_gain_mm += 1e3 * r.error_gain_m;
          row.fused_fraction += step.fused_chosen / static_cast<double>(nn::kParticles);
          row.degenerate_fraction += step.degenerate ? 1.0 : 0.0;
          ++row.steps;
        } while (!step.done);
        row.final_error_m += step.reward.chosen_error_m / options.episodes;
      }
      const double n = std::max(1, row.steps);
      for (double* v : {&row.total, &row.covariance, &row.score, &row.neff, &row.smoothness,
                        &row.gain, &row.action, &row.error, &row.regret, &row.regret_mm,
                        &row.error_gain_mm, &row.fused_fraction, &row.degenerate_fraction}) {
        *v /= n;
      }
      row.ms_per_step = static_cast<double>(MonotonicNowNs() - t0) * 1e-6 / n;
      rows.push_back(row);
    }
  }
  return rows;
}

std::string FormatRewardCheck(const std::vector<RewardCheckRow>& rows) {
  std::string out =
      "| scenario | a | steps | total | cov | score | neff | smooth | gain | action | error | "
      "regret | Δerr mm/step | ρ mm/step | final err m | fused | degenerate | ms/step |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const RewardCheckRow& r : rows) {
    out += fmt::format(
        "| {} | {:.2f} | {} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | "
        "{:.4f} | {:.4f} | {:+.3f} | {:+.3f} | {:.3f} | {:.2f} | {:.2f} | {:.1f} |\n",
        r.scenario, r.a, r.steps, r.total, r.covariance, r.score, r.neff, r.smoothness, r.gain,
        r.action, r.error, r.regret, r.error_gain_mm, r.regret_mm, r.final_error_m,
        r.fused_fraction, r.degenerate_fraction, r.ms_per_step);
  }
  return out;
}

}  // namespace doa::train
