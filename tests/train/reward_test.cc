#include "nn/train/reward.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace doa::train {
namespace {

// A 30-particle update whose p_z are given, with outcome poses and scores.
struct Fixture {
  std::vector<slam::ParticleRecord> records;
  std::vector<Pose2D> chosen;
  std::vector<double> weights;
  slam::UpdateRecord update;
  slam::UpdateOutcome outcome;

  Fixture(const Pose2D& matched, const Pose2D& kept, double mean_score, std::uint32_t beams,
          double neff) {
    records.assign(30, {});
    for (auto& r : records) r.matched_pose = matched;
    chosen.assign(30, kept);
    weights.assign(30, 1.0 / 30.0);
    update.particles = records;
    update.beams_used = beams;
    outcome.chosen_poses = chosen;
    outcome.weights = weights;
    outcome.mean_score = mean_score;
    outcome.neff = neff;
  }
  // p_u of every particle (default: the origin).
  void SetMotionPose(const Pose2D& motion) {
    for (auto& r : records) r.motion_pose = motion;
    update.particles = records;
  }
};

TEST(RewardTest, PaperTermsAreNormalisedAndWeightedAsEquation15) {
  Fixture f({1.0, 2.0, 0.0}, {1.0, 2.0, 0.0}, 150.0, 200, 15.0);
  RewardConfig config;  // paper
  const RewardTerms t = ComputeReward(config, f.update, f.outcome, 0.6, 0.2, nullptr);
  EXPECT_DOUBLE_EQ(t.variance_m2, 0.0);
  EXPECT_DOUBLE_EQ(t.covariance, 0.3);             // exp(0)
  EXPECT_DOUBLE_EQ(t.score, 0.3 * 150.0 / 200.0);  // score / beams
  EXPECT_DOUBLE_EQ(t.neff, 0.2 * 0.5);             // Neff / N
  EXPECT_NEAR(t.smoothness, -0.2 * 0.16, 1e-12);   // (0.6 − 0.2)²
  EXPECT_DOUBLE_EQ(t.gain, 0.0);
  EXPECT_DOUBLE_EQ(t.action, 0.0);
  EXPECT_NEAR(t.total, t.covariance + t.score + t.neff + t.smoothness, 1e-12);
}

TEST(RewardTest, CovarianceTermUsesTheDocumentedLengthUnit) {
  Fixture f({0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 0.0, 100, 30.0);
  // Half the particles 0.1 m left, half 0.1 m right: σx² = 0.01 m² = 1 unit² at 0.1 m.
  for (std::size_t i = 0; i < f.chosen.size(); ++i) f.chosen[i].x_m = i % 2 == 0 ? 0.1 : -0.1;
  RewardConfig config;
  const RewardTerms t = ComputeReward(config, f.update, f.outcome, 0.0, 0.0, nullptr);
  EXPECT_NEAR(t.variance_m2, 0.01, 1e-12);
  EXPECT_NEAR(t.covariance, 0.3 * std::exp(-1.0 / 3.0), 1e-12);
}

TEST(RewardTest, PrivilegedGainRewardsMovingTowardTheTruthAndChargesTheAction) {
  // p_z 0.1 m ahead of the truth, the kept pose 0.02 m ahead: Δ = 0.08 m of improvement.
  Fixture f({1.1, 0.0, 0.0}, {1.02, 0.0, 0.0}, 80.0, 100, 30.0);
  GroundTruth truth;
  truth.true_pose = {1.0, 0.0, 0.0};
  RewardConfig config;
  config.kind = RewardKind::kPrivileged;
  const RewardTerms t = ComputeReward(config, f.update, f.outcome, 0.8, 0.8, &truth);
  EXPECT_NEAR(t.error_gain_m, 0.08, 1e-12);
  EXPECT_NEAR(t.matched_error_m, 0.1, 1e-12);
  EXPECT_NEAR(t.chosen_error_m, 0.02, 1e-12);
  EXPECT_NEAR(t.gain, 0.5 + 0.5 * std::tanh(0.08 / 0.01), 1e-12);
  EXPECT_NEAR(t.action, -0.05 * 0.8, 1e-12);
  // Moving away from the truth costs: below the neutral 0.5.
  Fixture worse({1.02, 0.0, 0.0}, {1.1, 0.0, 0.0}, 80.0, 100, 30.0);
  EXPECT_LT(ComputeReward(config, worse.update, worse.outcome, 0.8, 0.8, &truth).gain, 0.5);
  // Nothing changed: exactly neutral.
  Fixture same({1.1, 0.0, 0.0}, {1.1, 0.0, 0.0}, 80.0, 100, 30.0);
  EXPECT_DOUBLE_EQ(ComputeReward(config, same.update, same.outcome, 0.0, 0.0, &truth).gain, 0.5);
}

TEST(RewardTest, DeadZoneCreditsOnlyTheGainBeyondIt) {
  GroundTruth truth;
  truth.true_pose = {1.0, 0.0, 0.0};
  RewardConfig config;
  config.kind = RewardKind::kPrivileged;
  config.gain_deadzone_m = 0.003;
  // A 2 mm improvement is inside the dead zone: neutral, as if nothing changed.
  Fixture small({1.01, 0.0, 0.0}, {1.008, 0.0, 0.0}, 80.0, 100, 30.0);
  const RewardTerms s = ComputeReward(config, small.update, small.outcome, 0.5, 0.5, &truth);
  EXPECT_NEAR(s.error_gain_m, 0.002, 1e-12);  // the raw Δ is still logged
  EXPECT_DOUBLE_EQ(s.gain, 0.5);
  // 8 cm of improvement is credited as 7.7 cm; 8 cm of harm as −7.7 cm.
  Fixture large({1.1, 0.0, 0.0}, {1.02, 0.0, 0.0}, 80.0, 100, 30.0);
  EXPECT_NEAR(ComputeReward(config, large.update, large.outcome, 0.5, 0.5, &truth).gain,
              0.5 + 0.5 * std::tanh(0.077 / 0.01), 1e-12);
  Fixture harm({1.02, 0.0, 0.0}, {1.1, 0.0, 0.0}, 80.0, 100, 30.0);
  EXPECT_NEAR(ComputeReward(config, harm.update, harm.outcome, 0.5, 0.5, &truth).gain,
              0.5 - 0.5 * std::tanh(0.077 / 0.01), 1e-12);
  config.gain_deadzone_m = -0.001;
  EXPECT_NE(ValidateRewardConfig(config).error().message.find("gain_deadzone_m"),
            std::string::npos);
}

TEST(RewardTest, LabelGateMakesTheGainNeutralOnUpdatesNotLabelledDegenerate) {
  // p_z 0.1 m off, the kept pose 0.02 m off: fusing helped by 8 cm.
  Fixture f({1.1, 0.0, 0.0}, {1.02, 0.0, 0.0}, 80.0, 100, 30.0);
  GroundTruth truth;
  truth.true_pose = {1.0, 0.0, 0.0};
  RewardConfig config;
  config.kind = RewardKind::kPrivileged;
  config.gain_only_when_degenerate = true;
  truth.degenerate = false;
  const RewardTerms plain = ComputeReward(config, f.update, f.outcome, 0.8, 0.8, &truth);
  EXPECT_DOUBLE_EQ(plain.gain, 0.5);
  EXPECT_NEAR(plain.error_gain_m, 0.08, 1e-12);   // still logged
  EXPECT_NEAR(plain.action, -0.05 * 0.8, 1e-12);  // the action cost still acts
  truth.degenerate = true;
  EXPECT_NEAR(ComputeReward(config, f.update, f.outcome, 0.8, 0.8, &truth).gain,
              0.5 + 0.5 * std::tanh(0.08 / 0.01), 1e-12);
}

TEST(RewardTest, CostGateChargesTheActionOnlyOnUpdatesNotLabelledDegenerate) {
  Fixture f({1.1, 0.0, 0.0}, {1.02, 0.0, 0.0}, 80.0, 100, 30.0);
  GroundTruth truth;
  truth.true_pose = {1.0, 0.0, 0.0};
  RewardConfig config;
  config.kind = RewardKind::kPrivileged;
  config.action_cost = 0.4;
  truth.degenerate = true;
  EXPECT_NEAR(ComputeReward(config, f.update, f.outcome, 0.8, 0.8, &truth).action, -0.4 * 0.8,
              1e-12);  // ungated: every update pays
  config.cost_only_when_not_degenerate = true;
  const RewardTerms degenerate = ComputeReward(config, f.update, f.outcome, 0.8, 0.8, &truth);
  EXPECT_EQ(degenerate.action, 0.0);
  truth.degenerate = false;
  const RewardTerms plain = ComputeReward(config, f.update, f.outcome, 0.8, 0.8, &truth);
  EXPECT_NEAR(plain.action, -0.4 * 0.8, 1e-12);
  EXPECT_NEAR(plain.total - degenerate.total, plain.action, 1e-12);  // the gain is ungated here
}

TEST(RewardTest, ErrorTermRewardsALowAbsoluteErrorOnlyWhenWeighted) {
  // p_z 0.1 m off, the kept pose 0.5 m off the truth.
  Fixture f({1.1, 0.0, 0.0}, {1.5, 0.0, 0.0}, 80.0, 100, 30.0);
  GroundTruth truth;
  truth.true_pose = {1.0, 0.0, 0.0};
  RewardConfig config;
  config.kind = RewardKind::kPrivileged;
  const RewardTerms off = ComputeReward(config, f.update, f.outcome, 0.5, 0.5, &truth);
  EXPECT_DOUBLE_EQ(off.error, 0.0);  // β_error = 0 by default: the shipped reward is unchanged
  config.beta_error = 2.0;
  config.error_scale_m = 0.25;
  const RewardTerms on = ComputeReward(config, f.update, f.outcome, 0.5, 0.5, &truth);
  EXPECT_NEAR(on.error, 2.0 * std::exp(-0.5 / 0.25), 1e-12);
  EXPECT_NEAR(on.total, off.total + on.error, 1e-12);
  // A smaller error earns more; the paper reward never sees the truth.
  Fixture close({1.1, 0.0, 0.0}, {1.05, 0.0, 0.0}, 80.0, 100, 30.0);
  EXPECT_GT(ComputeReward(config, close.update, close.outcome, 0.5, 0.5, &truth).error, on.error);
  config.kind = RewardKind::kPaper;
  EXPECT_DOUBLE_EQ(ComputeReward(config, f.update, f.outcome, 0.5, 0.5, &truth).error, 0.0);
  config.kind = RewardKind::kPrivileged;
  config.error_scale_m = 0.0;
  EXPECT_NE(ValidateRewardConfig(config).error().message.find("error_scale_m"), std::string::npos);
}

TEST(RewardTest, RegretComparesTheKeptCloudWithTheBetterOfMotionAndMatch) {
  // Truth at x = 1: p_z 0.1 m off (a stagnated match), p_u 0.02 m off, the kept pose 0.05 m off.
  Fixture f({1.1, 0.0, 0.0}, {1.05, 0.0, 0.0}, 80.0, 100, 30.0);
  f.SetMotionPose({1.02, 0.0, 0.0});
  GroundTruth truth;
  truth.true_pose = {1.0, 0.0, 0.0};
  RewardConfig config;
  config.kind = RewardKind::kPrivileged;
  const RewardTerms off = ComputeReward(config, f.update, f.outcome, 0.6, 0.6, &truth);
  EXPECT_DOUBLE_EQ(off.regret, 0.0);  // β_regret = 0 by default: the shipped reward is unchanged
  EXPECT_NEAR(off.motion_error_m, 0.02, 1e-12);
  EXPECT_NEAR(off.regret_m, 0.05 - 0.02, 1e-12);  // logged even when off
  config.beta_regret = 2.0;
  config.regret_scale_m = 0.01;
  const RewardTerms on = ComputeReward(config, f.update, f.outcome, 0.6, 0.6, &truth);
  EXPECT_NEAR(on.regret, -2.0 * std::tanh(0.03 / 0.01), 1e-12);
  EXPECT_NEAR(on.total, off.total + on.regret, 1e-12);
  // Keeping p_u (what a = 1 keeps here) has no regret; where the match is the better end,
  // keeping p_z has none either.
  Fixture at_motion({1.1, 0.0, 0.0}, {1.02, 0.0, 0.0}, 80.0, 100, 30.0);
  at_motion.SetMotionPose({1.02, 0.0, 0.0});
  EXPECT_NEAR(ComputeReward(config, at_motion.update, at_motion.outcome, 1.0, 1.0, &truth).regret,
              0.0, 1e-12);
  Fixture at_match({1.01, 0.0, 0.0}, {1.01, 0.0, 0.0}, 80.0, 100, 30.0);
  at_match.SetMotionPose({1.04, 0.0, 0.0});
  EXPECT_NEAR(ComputeReward(config, at_match.update, at_match.outcome, 0.0, 0.0, &truth).regret,
              0.0, 1e-12);
  // Under the label gate it counts on degenerate updates only.
  config.gain_only_when_degenerate = true;
  truth.degenerate = false;
  EXPECT_DOUBLE_EQ(ComputeReward(config, f.update, f.outcome, 0.6, 0.6, &truth).regret, 0.0);
  truth.degenerate = true;
  EXPECT_NEAR(ComputeReward(config, f.update, f.outcome, 0.6, 0.6, &truth).regret, on.regret,
              1e-12);
  config.gain_only_when_degenerate = false;
  config.kind = RewardKind::kPaper;
  EXPECT_DOUBLE_EQ(ComputeReward(config, f.update, f.outcome, 0.6, 0.6, &truth).regret, 0.0);
  config.kind = RewardKind::kPrivileged;
  config.regret_scale_m = 0.0;
  EXPECT_NE(ValidateRewardConfig(config).error().message.find("regret_scale_m"), std::string::npos);
}

// Under the directional fusion a = 1 keeps neither p_u nor p_z: the regret's "a = 1 end" is the
// cloud it would keep (GroundTruth::a1_end). Against p_u, a kept cloud better than both would
// have a negative regret whatever a did.
TEST(RewardTest, RegretTakesTheGivenAOneEndInsteadOfTheMotionCloud) {
  // Truth at x = 1: p_z 0.1 m off, p_u 0.08 m off, a = 1's directional cloud 0.01 m off, the
  // kept cloud 0.03 m off.
  Fixture f({1.1, 0.0, 0.0}, {1.03, 0.0, 0.0}, 80.0, 100, 30.0);
  f.SetMotionPose({1.0, 0.08, 0.0});
  GroundTruth truth;
  truth.true_pose = {1.0, 0.0, 0.0};
  RewardConfig config;
  config.kind = RewardKind::kPrivileged;
  config.beta_regret = 1.0;
  config.regret_scale_m = 0.01;
  EXPECT_NEAR(ComputeReward(config, f.update, f.outcome, 0.9, 0.9, &truth).regret_m, 0.03 - 0.08,
              1e-12);
  const std::vector<Pose2D> a1_end(30, Pose2D{1.01, 0.0, 0.0});
  truth.a1_end = a1_end;
  EXPECT_NEAR(ComputeReward(config, f.update, f.outcome, 0.9, 0.9, &truth).regret_m, 0.03 - 0.01,
              1e-12);
  // A cloud of the wrong size is ignored (p_u again), never read past its end.
  const std::vector<Pose2D> short_end(3, Pose2D{1.01, 0.0, 0.0});
  truth.a1_end = short_end;
  EXPECT_NEAR(ComputeReward(config, f.update, f.outcome, 0.9, 0.9, &truth).regret_m, 0.03 - 0.08,
              1e-12);
}

TEST(RewardTest, LogRegretKeepsPullingTowardTheBetterEnd) {
  // p_z 0.1 m off, p_u exact: the kept pose 0.05 m / 0.005 m off stands for a = 0.5 / 0.95.
  GroundTruth truth;
  truth.true_pose = {1.0, 0.0, 0.0};
  RewardConfig config;
  config.kind = RewardKind::kPrivileged;
  config.beta_regret = 1.0;
  config.regret_scale_m = 0.01;
  auto regret_at = [&](double kept_x) {
    Fixture f({1.1, 0.0, 0.0}, {kept_x, 0.0, 0.0}, 80.0, 100, 30.0);
    f.SetMotionPose({1.0, 0.0, 0.0});
    return ComputeReward(config, f.update, f.outcome, 0.9, 0.9, &truth).regret;
  };
  const double tanh_gap = regret_at(1.005) - regret_at(1.05);
  config.regret_log = true;
  EXPECT_NEAR(regret_at(1.05), -std::log1p(5.0), 1e-9);
  const double log_gap = regret_at(1.005) - regret_at(1.05);
  // ln(6) − ln(1.5) = 1.39 against tanh(5) − tanh(0.5) = 0.54: the tanh has saturated at 5 cm.
  EXPECT_NEAR(log_gap, std::log(6.0 / 1.5), 1e-9);
  EXPECT_GT(log_gap, 2.0 * tanh_gap);
  EXPECT_NEAR(regret_at(1.0), 0.0, 1e-9);
  // A kept cloud better than both ends earns no bonus in the log shape.
  Fixture mix({1.1, 0.0, 0.0}, {1.0, 0.0, 0.0}, 80.0, 100, 30.0);
  mix.SetMotionPose({1.02, 0.0, 0.0});
  EXPECT_EQ(ComputeReward(config, mix.update, mix.outcome, 0.5, 0.5, &truth).regret, 0.0);
}

TEST(RewardTest, WorldFromOdomIsAppliedBeforeComparingWithTheTruth) {
  Fixture f({1.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, 80.0, 100, 30.0);
  GroundTruth truth;
  truth.world_from_odom = {10.0, 5.0, std::numbers::pi / 2};  // odom (1, 0) → world (10, 6)
  truth.true_pose = {10.0, 6.0, std::numbers::pi / 2};
  RewardConfig config;
  config.kind = RewardKind::kPrivileged;
  const RewardTerms t = ComputeReward(config, f.update, f.outcome, 0.0, 0.0, &truth);
  EXPECT_NEAR(t.chosen_error_m, 0.0, 1e-12);
}

TEST(RewardTest, ConfigValidationNamesTheField) {
  RewardConfig config;
  EXPECT_TRUE(ValidateRewardConfig(config).ok());
  config.gain_scale_m = 0.0;
  const Status s = ValidateRewardConfig(config);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("gain_scale_m"), std::string::npos) << s.error().message;
  config = {};
  config.beta_score = -1.0;
  EXPECT_NE(ValidateRewardConfig(config).error().message.find("beta_score"), std::string::npos);
  EXPECT_TRUE(ParseRewardKind("paper").ok());
  EXPECT_EQ(*ParseRewardKind("privileged"), RewardKind::kPrivileged);
  EXPECT_FALSE(ParseRewardKind("gt").ok());
}

}  // namespace
}  // namespace doa::train
