#include "nn/train/reward.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace doa::train {

Result<RewardKind> ParseRewardKind(std::string_view text) {
  if (text == "paper") return RewardKind::kPaper;
  if (text == "privileged") return RewardKind::kPrivileged;
  return Error{fmt::format("reward '{}' is not paper or privileged", text)};
}

std::string_view RewardKindName(RewardKind kind) {
  return kind == RewardKind::kPaper ? "paper" : "privileged";
}

Status ValidateRewardConfig(const RewardConfig& c) {
  const auto non_negative = [](std::string_view name, double v) -> Status {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      return Error{fmt::format("reward.{} must be a finite number >= 0 (got {})", name, v)};
    }
    return Status::Ok();
  };
  const auto positive = [](std::string_view name, double v) -> Status {
    if (!(v > 0.0) || !std::isfinite(v)) {
      return Error{fmt::format("reward.{} must be a finite number > 0 (got {})", name, v)};
    }
    return Status::Ok();
  };
  for (const Status& s :
       {non_negative("beta_covariance", c.beta_covariance),
        non_negative("beta_score", c.beta_score), non_negative("beta_neff", c.beta_neff),
        non_negative("beta_smoothness", c.beta_smoothness),
        positive("sigma_unit_m", c.sigma_unit_m), non_negative("beta_gain", c.beta_gain),
        positive("gain_scale_m", c.gain_scale_m),
        non_negative("gain_deadzone_m", c.gain_deadzone_m),
        non_negative("action_cost", c.action_cost), non_negative("beta_error", c.beta_error),
        positive("error_scale_m", c.error_scale_m), non_negative("beta_regret", c.beta_regret),
        positive("regret_scale_m", c.regret_scale_m)}) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

namespace {

double Distance(const Pose2D& a, const Pose2D& b) {
  return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
}

// Soft threshold: sign(Δ)·max(0, |Δ| − deadzone).
double ShrinkTowardZero(double value, double deadzone) {
  if (value > deadzone) return value - deadzone;
  if (value < -deadzone) return value + deadzone;
  return 0.0;
}

}  // namespace

RewardTerms ComputeReward(const RewardConfig& config, const slam::UpdateRecord& update,
                          const slam::UpdateOutcome& outcome, double a, double previous_a,
                          const GroundTruth* truth) {
  RewardTerms t;
  const std::span<const Pose2D> chosen = outcome.chosen_poses;
  const double n = static_cast<double>(chosen.size());
  if (chosen.empty()) return t;

  // σx² + σy² of the cloud the filter continues with (population variances).
  double mx = 0.0;
  double my = 0.0;
  for (const Pose2D& p : chosen) {
    mx += p.x_m;
    my += p.y_m;
  }
  mx /= n;
  my /= n;
  double variance = 0.0;
  for (const Pose2D& p : chosen)
    variance += (p.x_m - mx) * (p.x_m - mx) + (p.y_m - my) * (p.y_m - my);
  t.variance_m2 = variance / n;
  const double unit2 = config.sigma_unit_m * config.sigma_unit_m;
  t.covariance = config.beta_covariance * std::exp(-(t.variance_m2 / unit2) / 3.0);

  // Score per beam: each beam adds at most exp(0) = 1.
  const double beams = std::max<double>(1.0, static_cast<double>(update.beams_used));
  t.score = config.beta_score * std::clamp(outcome.mean_score / beams, 0.0, 1.0);
  t.neff = config.beta_neff * std::clamp(outcome.neff / n, 0.0, 1.0);
  const double da = std::clamp(a, 0.0, 1.0) - std::clamp(previous_a, 0.0, 1.0);
  t.smoothness = -config.beta_smoothness * da * da;

  if (truth != nullptr && update.particles.size() == chosen.size()) {
    double matched_error = 0.0;
    double motion_error = 0.0;
    double chosen_error = 0.0;
    for (std::size_t i = 0; i < chosen.size(); ++i) {
      matched_error += Distance(Compose(truth->world_from_odom, update.particles[i].matched_pose),
                                truth->true_pose);
      motion_error += Distance(Compose(truth->world_from_odom, update.particles[i].motion_pose),
                               truth->true_pose);
      chosen_error += Distance(Compose(truth->world_from_odom, chosen[i]), truth->true_pose);
    }
    t.matched_error_m = matched_error / n;
    t.chosen_error_m = chosen_error / n;
    t.motion_error_m = motion_error / n;
    t.error_gain_m = t.matched_error_m - t.chosen_error_m;
    double a1_end_error_m = t.motion_error_m;
    if (truth->a1_end.size() == chosen.size()) {
      double sum = 0.0;
      for (const Pose2D& p : truth->a1_end)
        sum += Distance(Compose(truth->world_from_odom, p), truth->true_pose);
      a1_end_error_m = sum / n;
    }
    t.regret_m = t.chosen_error_m - std::min(a1_end_error_m, t.matched_error_m);
    if (config.kind == RewardKind::kPrivileged) {
      const bool credited = truth->degenerate || !config.gain_only_when_degenerate;
      const double credited_gain_m =
          credited ? ShrinkTowardZero(t.error_gain_m, config.gain_deadzone_m) : 0.0;
      t.gain = config.beta_gain * (0.5 + 0.5 * std::tanh(credited_gain_m / config.gain_scale_m));
      const bool charged = !truth->degenerate || !config.cost_only_when_not_degenerate;
      t.action = charged ? -config.action_cost * std::clamp(a, 0.0, 1.0) : 0.0;
      t.error = config.beta_error * std::exp(-t.chosen_error_m / config.error_scale_m);
      // The same label gate as the gain: off the labelled-degenerate updates the regret is 0
      // and only the action cost acts (a mix of p_u and p_z is often better than either end in
      // a feature-rich scene, so the ungated regret asks for a ≈ 0.5 there;
      // docs/experiments/2026-12-22-training-probe-and-regret-reward.md).
      const double regret_units = t.regret_m / config.regret_scale_m;
      const double shaped =
          config.regret_log ? std::log1p(std::max(regret_units, 0.0)) : std::tanh(regret_units);
      t.regret = credited ? -config.beta_regret * shaped : 0.0;
    }
  }
  t.total = t.covariance + t.score + t.neff + t.smoothness + t.gain + t.action + t.error + t.regret;
  return t;
}

}  // namespace doa::train
