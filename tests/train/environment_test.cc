#include "nn/train/environment.h"

#include <gtest/gtest.h>

#include "tests/train/tiny_scenario.h"

namespace doa::train {
namespace {

EnvironmentOptions TinyOptions() {
  EnvironmentOptions o;
  o.scenario = testing::WriteTinyScenario("env");
  o.episode_steps = 15;
  o.reward.kind = RewardKind::kPrivileged;
  return o;
}

struct Rollout {
  std::vector<double> rewards;
  std::vector<float> first_values;
};

Rollout RunEpisode(Environment& env, const EpisodeSpec& spec, double a) {
  Rollout r;
  EXPECT_TRUE(env.Reset(spec).ok());
  StepResult step;
  do {
    r.first_values.push_back(env.Observation().current.values[0]);
    step = env.Step(a);
    r.rewards.push_back(step.reward.total);
  } while (!step.done);
  return r;
}

TEST(EnvironmentTest, AnEpisodeIsDeterministicAndBoundedByTheStepLimit) {
  auto env = Environment::Create(TinyOptions());
  ASSERT_TRUE(env.ok()) << env.error().message;
  EpisodeSpec spec{11, 12, 0.5};
  const Rollout first = RunEpisode(**env, spec, 0.3);
  const Rollout second = RunEpisode(**env, spec, 0.3);
  EXPECT_EQ(first.rewards.size(), 15U);
  EXPECT_EQ(first.rewards, second.rewards);
  EXPECT_EQ(first.first_values, second.first_values);
  // Other sensor noise: other rewards.
  const Rollout other = RunEpisode(**env, EpisodeSpec{13, 12, 0.5}, 0.3);
  EXPECT_NE(first.rewards, other.rewards);
}

TEST(EnvironmentTest, FirstStateRepeatsTheCurrentTokenAndLaterStatesCarryThePrevious) {
  auto env = Environment::Create(TinyOptions());
  ASSERT_TRUE(env.ok());
  ASSERT_TRUE((*env)->Reset({1, 2, 0.0}).ok());
  const nn::TokenPair first = (*env)->Observation();
  EXPECT_EQ(first.previous.values, first.current.values);
  ASSERT_FALSE((*env)->Step(0.0).done);
  const nn::TokenPair second = (*env)->Observation();
  EXPECT_EQ(second.previous.values, first.current.values);
}

TEST(EnvironmentTest, TheAppliedActionIsClampedAndAStartBeyondTheRouteIsAnError) {
  auto env = Environment::Create(TinyOptions());
  ASSERT_TRUE(env.ok());
  ASSERT_TRUE((*env)->Reset({1, 2, 0.0}).ok());
  EXPECT_DOUBLE_EQ((*env)->Step(1.7).applied_a, 1.0);
  const Status s = (*env)->Reset({1, 2, 100.0});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("outside the route"), std::string::npos) << s.error().message;
}

TEST(EnvironmentTest, OptionsAreChecked) {
  EnvironmentOptions o = TinyOptions();
  o.episode_steps = 0;
  EXPECT_FALSE(Environment::Create(o).ok());
  o = TinyOptions();
  o.scenario = "no-such-scenario";
  EXPECT_FALSE(Environment::Create(o).ok());
}

}  // namespace
}  // namespace doa::train
