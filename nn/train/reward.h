// The training reward: the DOA paper's eq. (15) with every term normalised to [0, 1], and the
// optional simulation-only ("privileged") terms that make the reward depend on what the action
// actually did to the pose error. Pure functions of one filter update, so they are unit-tested
// without a simulator.
//
// Eq. (15):  R = β1·exp(−(σx² + σy²)/3) + β2·score + β3·Neff − β4·(a_t − a_{t−1})²
// Normalisation (nn/train/README.md, "Reward"):
//   σx², σy²  sample variances of the chosen poses (after fusion) in units of sigma_unit_m²
//             (default 0.1 m: a 10 cm spread in x and y gives exp(−2/3) ≈ 0.51);
//   score     mean scan-match score of the chosen poses / beams used by the matcher, ∈ [0, 1]
//             (each beam contributes exp(−d²/σ) ≤ 1);
//   Neff      effective sample size after the likelihood / N, ∈ [1/N, 1];
//   (a_t − a_{t−1})² is already in [0, 1].
//
// What eq. (15) says about a in our filter (measured with `doa-train reward-check`,
// docs/training/fusion-acceptance.md): in the corridors, where a cuts the error tenfold, its sum
// is *lower* for a > 0 (the covariance term falls once the cloud stops collapsing onto the
// stagnated matcher pose); in feature-rich scenes it is flat in a. The privileged variant adds
//   gain      0.5 + 0.5·tanh(Δ / gain_scale_m), Δ = mean_i |p_z,i − x_true| − mean_i |p_chosen,i −
//             x_true| (metres, world frame): how much this update's fusion moved the particles
//             toward the ground truth (0.5 when it changed nothing). This is a = 0's
//             counterfactual for free, since p_z is exactly what a = 0 keeps;
//   action    −action_cost·a: prefer the scan matcher when both are equally good, so that a
//             stays low in feature-rich scenes (detection) where fusion changes nothing.
//   dead zone Δ is shrunk toward 0 by gain_deadzone_m before the tanh (0 by default: the
//             shipped agent's reward): a fusion that moves the particles by a few millimetres
//             toward the truth earns nothing. Why: under the exploring policy such millimetre
//             gains credit fusing in feature-rich scenes (gain term 0.57–0.62 > 0.5 of a = 0),
//             where a steady a costs over a whole run
//             (docs/experiments/2026-12-15-training-input-scale-worn-odometry-action-cost.md).
//   labelled  with gain_only_when_degenerate the gain counts only on updates whose revolution
//             the simulator labels degenerate; elsewhere it is the neutral 0.5 and only the
//             action cost acts, so the feature-rich optimum is a = 0 whatever the millimetre
//             gains of a single update say. Simulation only, like the gain itself; the policy
//             still sees only the particle clouds.
//   error     β_error·exp(−e / error_scale_m), e = mean_i |p_chosen,i − x_true| (0 by default):
//             the absolute error of the cloud the filter continues with — issue 7's "rewards low
//             ground-truth pose error". Why, beside the gain: the gain is one update's
//             counterfactual and is myopic near a = 1. In a smooth corridor Δ is the same at
//             a = 0.9 and 0.99 (54.8 / 52.9 mm per update) while the error after 200 updates
//             halves (3.9 → 2.1 m; 600 updates of the featureless corridor: 18.9 → 4.8 m) —
//             what a ≈ 1 buys is which particles survive the later resamplings, which only the
//             error itself sees
//             (docs/experiments/2026-12-21-training-what-limits-the-corridor-a.md). Its credit
//             spans many updates, so it is meant to be used with GAE (--gae-lambda).
//   regret    −β_regret·tanh(ρ / regret_scale_m), ρ = e_chosen − min(e_u, e_z) (0 by default),
//             e_u = mean_i |p_u,i − x_true|, e_z = mean_i |p_z,i − x_true|: how much worse the
//             kept cloud is than the better of the two clouds this update offered. p_u is what
//             a = 1 would have kept (eq. 12; under the directional fusion e_u is the error of
//             the directional a = 1 cloud, GroundTruth::a1_end) and p_z what a = 0 keeps, so
//             both ends are counterfactuals at no cost. Why, beside the gain: the gain Δ ≈ a·d is
//             linear in a with a state-dependent slope d, so near a = 1 it varies with d whatever
//             the action did, and a 0.9 and a 0.99 differ by 0.09·d in a term of size d. The regret
//             ≈ (1 − a)·d in a stagnating corridor and ≈ a·d' where the matcher is right: it goes
//             to 0 at the better end, so a small scale resolves 0.9 from 0.99 (5 mm against 0.5 mm
//             per update) without saturating there, and it needs no label
//             (docs/experiments/2026-12-22-training-probe-and-regret-reward.md). Negative ρ (a mix
//             better than both ends) earns a bonus. Gated by the labels like the gain when
//             gain_only_when_degenerate is set (0 elsewhere).
//   log shape with regret_log the regret term is −β_regret·ln(1 + max(ρ, 0) / regret_scale_m)
//             instead (off by default). Why: in a stagnating corridor ρ ≈ (1 − a)·d, so its slope
//             in a is β/(1 − a + scale/d) — it grows toward a = 1 and, times the sigmoid's slope
//             a(1 − a), pulls the logit with a constant force up to a ≈ 1 − scale/d, where the
//             tanh had flattened: agents at a ≈ 0.985 in the featureless corridor still lost
//             2.3–6.2 m over 1070 updates, a = 1.000 lost 0.7 m
//             (docs/experiments/2026-12-22-training-per-label-advantages-log-regret.md). No bonus
//             for ρ < 0.
//   cost gate with cost_only_when_not_degenerate the action cost counts only on updates the
//             simulator labels not degenerate (off by default: every update). Why: on labelled
//             updates the cost works against the regret, and a cost large enough to take a
//             feature-rich scene to a ≈ 0 took the corridors down with it (0.4: corridors
//             a 0.08 after 100 episodes;
//             docs/experiments/2026-12-22-training-per-label-advantages-log-regret.md); gated, each
//             label's updates see one pull only.
// The policy's input stays the particle clouds; only the reward sees the ground truth.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "common/pose2d.h"
#include "common/result.h"
#include "slam/update_record.h"

namespace doa::train {

enum class RewardKind {
  kPaper,       // eq. (15) only
  kPrivileged,  // eq. (15) + ground-truth gain + action cost (simulation only)
};

Result<RewardKind> ParseRewardKind(std::string_view text);
std::string_view RewardKindName(RewardKind kind);

struct RewardConfig {
  RewardKind kind = RewardKind::kPaper;
  // Eq. (15)'s weights (the paper's empirically best combination).
  double beta_covariance = 0.3;
  double beta_score = 0.3;
  double beta_neff = 0.2;
  double beta_smoothness = 0.2;
  double sigma_unit_m = 0.1;  // length unit of σx², σy² in the exp term
  // Privileged terms (ignored for kPaper).
  double beta_gain = 1.0;
  double gain_scale_m = 0.01;
  double gain_deadzone_m = 0.0;  // |Δ| below this earns no gain; larger Δ is shrunk by it
  // The gain is neutral (and the regret 0) on updates labelled not degenerate.
  bool gain_only_when_degenerate = false;
  double action_cost = 0.05;
  // The action cost is 0 on updates labelled degenerate.
  bool cost_only_when_not_degenerate = false;
  double beta_error = 0.0;       // weight of the absolute-error term (0: off, the shipped reward)
  double error_scale_m = 1.0;    // e at which the error term has fallen to 1/e
  double beta_regret = 0.0;      // weight of the regret term (0: off, the shipped reward)
  double regret_scale_m = 0.01;  // tanh scale of the regret ρ (log shape: ρ of ln 2)
  bool regret_log = false;       // −β·ln(1 + ρ⁺/scale) instead of −β·tanh(ρ/scale)
};

// Checks ranges; the error names the field.
Status ValidateRewardConfig(const RewardConfig& config);

// Each term as it enters the sum (weights applied), plus the raw quantities for the logs.
struct RewardTerms {
  double covariance = 0.0;  // β1·exp(−(σx² + σy²)/3)
  double score = 0.0;       // β2·score/beams
  double neff = 0.0;        // β3·Neff/N
  double smoothness = 0.0;  // −β4·(a_t − a_{t−1})²
  double gain = 0.0;        // β_gain·(0.5 + 0.5·tanh(Δ/scale)), privileged only
  double action = 0.0;      // −action_cost·a, privileged only
  double error = 0.0;       // β_error·exp(−e/error_scale_m), privileged only
  double regret = 0.0;      // −β_regret·tanh(ρ/regret_scale_m), privileged only
  double total = 0.0;
  // Raw values.
  double variance_m2 = 0.0;      // σx² + σy² of the chosen poses, m²
  double error_gain_m = 0.0;     // Δ above, m (computed whenever the truth is given; before the
                                 // dead zone)
  double chosen_error_m = 0.0;   // mean_i |p_chosen,i − x_true|, m
  double matched_error_m = 0.0;  // mean_i |p_z,i − x_true|, m
  double motion_error_m = 0.0;   // mean_i |p_u,i − x_true|, m
  double regret_m = 0.0;         // ρ above, m (computed whenever the truth is given)
};

// The ground truth of one update, for the privileged terms and the logs.
struct GroundTruth {
  Pose2D true_pose;         // world frame, at the update's stamp
  Pose2D world_from_odom;   // maps the filter's (odometry) frame into the world frame
  bool degenerate = false;  // the simulator's label of the update's revolution
  // The cloud a = 1 would keep (filter frame, one pose per particle), for the regret's "a = 1
  // end". Empty: p_u, which is what a = 1 keeps under eq. 12's centroid shift. Under the
  // directional fusion a = 1 keeps p_z's lateral position and heading and p_u's along-axis
  // position, which is better than both p_u and p_z in a corridor: against min(e_u, e_z) every
  // a near 1 has a negative regret (no signal) and the policy drifts to a ≈ 0 (measured: a
  // retrain at the directional fusion detected 0.2 % of a featureless corridor's updates).
  std::span<const Pose2D> a1_end;
};

// a_t and a_{t−1} as applied (clamped). `truth` may be null (real data): the privileged terms
// are then 0 and the raw errors are left at 0.
RewardTerms ComputeReward(const RewardConfig& config, const slam::UpdateRecord& update,
                          const slam::UpdateOutcome& outcome, double a, double previous_a,
                          const GroundTruth* truth);

}  // namespace doa::train
