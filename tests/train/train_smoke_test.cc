// The trainer end to end on the tiny room (CI-sized): a few PPO iterations must raise the
// return of the deterministic policy above the random initial network's, the run must be
// reproducible, and the export must pass the engines' parity check on the recorded states.
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/source_paths.h"
#include "nn/torch_model/doa_torch_model.h"
#include "nn/train/export.h"
#include "nn/train/ppo.h"
#include "nn/train/rollout.h"
#include "nn/train/separability_probe.h"
#include "nn/train/train_options.h"
#include "nn/train/trainer.h"
#include "tests/train/tiny_scenario.h"

namespace doa::train {
namespace {

TrainConfig TinyConfig(const std::string& run_dir, const std::string& scenario) {
  TrainConfig c;
  c.run_dir = run_dir;
  c.seed = 3;
  c.workers = 2;
  c.episodes_per_iteration = 2;
  c.environment.episode_steps = 20;
  // A clear signal for a short run: every unit of a costs 0.3 per step.
  c.environment.reward.kind = RewardKind::kPrivileged;
  c.environment.reward.action_cost = 0.3;
  c.ppo.minibatch = 40;
  c.exploration = {0.8, 0.5};
  StageConfig stage;
  stage.name = "tiny";
  stage.scenarios = {scenario};
  stage.episodes = 12;
  c.stages = {stage};
  c.checkpoint_every = 4;
  c.quiet = true;
  c.plot = false;
  return c;
}

// Mean return of the deterministic policy over fixed evaluation episodes.
double EvaluateReturn(const nn::NetworkWeights& weights, const TrainConfig& config) {
  RolloutPool pool(2, config.environment);
  std::vector<EpisodeTask> tasks;
  for (int i = 0; i < 4; ++i) {
    EpisodeTask t;
    t.index = 500 + i;
    t.scenario = config.stages[0].scenarios[0];
    t.spec = {static_cast<std::uint64_t>(900 + i), static_cast<std::uint64_t>(77 + i), 0.2 * i};
    t.deterministic = true;
    tasks.push_back(t);
  }
  auto records = pool.Run(weights, tasks);
  EXPECT_TRUE(records.ok()) << records.error().message;
  double sum = 0.0;
  for (const EpisodeRecord& r : *records) sum += r.Return();
  return sum / static_cast<double>(tasks.size());
}

std::string RunDir(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("doa-train-smoke-" + std::to_string(getpid()) + "-" + name))
      .string();
}

// Both runs' final/model.pt hold bit-identical parameters.
void ExpectSameFinalModel(const std::string& run_a, const std::string& run_b) {
  nn::DoaNet a, b;
  torch::load(a, run_a + "/final/model.pt");
  torch::load(b, run_b + "/final/model.pt");
  const auto pa = a->parameters();
  const auto pb = b->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_TRUE(torch::equal(pa[i], pb[i])) << "parameter " << i;
  }
}

TEST(TrainSmokeTest, PpoImprovesTheReturnAndTheExportPassesParity) {
  const std::string scenario = testing::WriteTinyScenario("smoke");
  const TrainConfig config = TinyConfig(RunDir("a"), scenario);
  torch::set_num_threads(1);
  torch::manual_seed(config.seed);
  nn::DoaNet initial;  // what Train starts from: the same seed, the same construction
  const double before = EvaluateReturn(nn::ToNetworkWeights(*initial), config);

  ASSERT_TRUE(Train(config).ok());
  nn::DoaNet trained;
  torch::load(trained, config.run_dir + "/final/model.pt");
  const double after = EvaluateReturn(nn::ToNetworkWeights(*trained), config);
  std::printf("deterministic return over 20 steps: initial %.3f, after 12 episodes %.3f\n", before,
              after);
  EXPECT_GT(after, before + 0.5);

  auto states = ReadRecordedStates(config.run_dir + "/final/states.bin");
  ASSERT_TRUE(states.ok()) << states.error().message;
  ASSERT_GE(states->size(), 20U);
  auto exported =
      ExportPolicy(*trained, *states, config.environment.normalization, config.run_dir + "/export");
  ASSERT_TRUE(exported.ok()) << exported.error().message;
  std::printf("%s\n%s\n", FormatParity(exported->float_parity).c_str(),
              FormatParity(exported->f16_parity).c_str());
  EXPECT_TRUE(exported->float_parity.ok);
  EXPECT_LE(exported->float_parity.max_float_optimized, kFloatParityBudget);
  EXPECT_LE(exported->float_parity.max_fixed, kFixedParityBudget);
  std::filesystem::remove_all(config.run_dir);
}

TEST(TrainSmokeTest, ResumingFromACheckpointReproducesTheUninterruptedRun) {
  const std::string scenario = testing::WriteTinyScenario("resume");
  TrainConfig whole = TinyConfig(RunDir("whole"), scenario);
  whole.stages[0].episodes = 6;
  ASSERT_TRUE(Train(whole).ok());
  // The same run stopped after 2 iterations (4 episodes, at a checkpoint) and resumed.
  TrainConfig part = whole;
  part.run_dir = RunDir("parts");
  part.checkpoint_every = 2;
  part.max_iterations = 2;
  ASSERT_TRUE(Train(part).ok());
  EXPECT_FALSE(std::filesystem::exists(part.run_dir + "/final/model.pt"));
  TrainConfig rest = part;
  rest.max_iterations = 0;
  rest.resume = true;
  ASSERT_TRUE(Train(rest).ok());
  ExpectSameFinalModel(whole.run_dir, part.run_dir);
  std::filesystem::remove_all(whole.run_dir);
  std::filesystem::remove_all(part.run_dir);
}

// Every stage's end is kept as checkpoint-stage<N>/; resuming a copy of it in a new run
// directory (how a later stage is rerun with other options) continues exactly where the
// uninterrupted run went on.
TEST(TrainSmokeTest, TheEndOfEachStageIsKeptAndABranchFromItReproducesTheRun) {
  const std::string scenario = testing::WriteTinyScenario("branch");
  TrainConfig whole = TinyConfig(RunDir("stages"), scenario);
  whole.stages[0].episodes = 2;
  StageConfig second = whole.stages[0];
  second.name = "second";
  second.freeze_backbone = true;
  whole.stages.push_back(second);
  ASSERT_TRUE(Train(whole).ok());
  const std::string snapshot = whole.run_dir + "/checkpoint-stage1";
  ASSERT_TRUE(std::filesystem::exists(snapshot + "/model.pt"));
  ASSERT_TRUE(std::filesystem::exists(whole.run_dir + "/checkpoint-stage2/state.txt"));
  EXPECT_FALSE(std::filesystem::exists(snapshot + ".partial"));
  std::ifstream state(snapshot + "/state.txt");
  std::string text;
  for (std::string line; std::getline(state, line);) text += line + "\n";
  EXPECT_NE(text.find("stage=1\nepisode_in_stage=0\nglobal_episode=2\n"), std::string::npos)
      << text;

  TrainConfig branch = whole;
  branch.run_dir = RunDir("branch");
  std::filesystem::create_directories(branch.run_dir);
  std::filesystem::copy(snapshot, branch.run_dir + "/checkpoint",
                        std::filesystem::copy_options::recursive);
  std::filesystem::copy_file(whole.run_dir + "/episodes.csv", branch.run_dir + "/episodes.csv");
  branch.resume = true;
  ASSERT_TRUE(Train(branch).ok());
  ExpectSameFinalModel(whole.run_dir, branch.run_dir);
  std::filesystem::remove_all(whole.run_dir);
  std::filesystem::remove_all(branch.run_dir);
}

TEST(TrainSmokeTest, AblationPresetsChangeTheStages) {
  auto e1 = ParseTrainCommand({"--run-dir", "x"});
  ASSERT_TRUE(e1.ok()) << e1.error().message;
  ASSERT_EQ(e1->config.stages.size(), 2U);
  EXPECT_EQ(e1->config.stages[0].scenarios, std::vector<std::string>{"train-warehouse"});
  EXPECT_TRUE(e1->config.stages[1].freeze_backbone);
  EXPECT_EQ(e1->config.stages[0].episodes + e1->config.stages[1].episodes, 1000);
  EXPECT_DOUBLE_EQ(e1->config.ppo.learning_rate, 0.002);
  EXPECT_DOUBLE_EQ(e1->config.ppo.gamma, 0.98);
  EXPECT_EQ(e1->config.ppo.epochs, 5);
  auto e4 = ParseTrainCommand({"--run-dir", "x", "--ablation", "E4"});
  ASSERT_TRUE(e4.ok());
  EXPECT_EQ(e4->config.stages.size(), 1U);
  EXPECT_FALSE(e4->config.ppo.use_critic);
  EXPECT_FALSE(e4->config.stages[0].freeze_backbone);
  auto e5 = ParseTrainCommand({"--run-dir", "x", "--ablation", "E5"});
  ASSERT_TRUE(e5.ok());
  EXPECT_TRUE(e5->config.stages[1].freeze_neck);
  auto e6 = ParseTrainCommand({"--run-dir", "x", "--ablation", "E6"});
  ASSERT_TRUE(e6.ok());
  EXPECT_TRUE(e6->config.separate_critic);
  auto bad = ParseTrainCommand({"--run-dir", "x", "--ablation", "E9"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("E1..E6"), std::string::npos);
  EXPECT_FALSE(ParseTrainCommand({"--run-dir", "x", "--gamma", "1.5"}).ok());
  auto limited = ParseTrainCommand({"--run-dir", "x", "--max-iterations", "3"});
  ASSERT_TRUE(limited.ok()) << limited.error().message;
  EXPECT_EQ(limited->config.max_iterations, 3);
  EXPECT_FALSE(ParseTrainCommand({"--run-dir", "x", "--max-iterations", "-1"}).ok());
  EXPECT_FALSE(ParseTrainCommand({"--lr", "0.1"}).ok());  // no --run-dir
}

TEST(TrainSmokeTest, TheGainDeadZoneAndLabelGateAreOptionsTheRunRecords) {
  auto plain = ParseTrainCommand({"--run-dir", "x"});
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->config.environment.reward.gain_deadzone_m, 0.0);
  EXPECT_FALSE(plain->config.environment.reward.gain_only_when_degenerate);
  auto gated = ParseTrainCommand(
      {"--run-dir", "x", "--gain-deadzone", "0.003", "--gain-when-degenerate", "--seed", "4"});
  ASSERT_TRUE(gated.ok()) << gated.error().message;
  EXPECT_EQ(gated->config.environment.reward.gain_deadzone_m, 0.003);
  EXPECT_TRUE(gated->config.environment.reward.gain_only_when_degenerate);
  EXPECT_EQ(gated->config.seed, 4U);
  const std::string described = DescribeTrainConfig(*gated);
  EXPECT_NE(described.find("gain_deadzone_m = 0.003"), std::string::npos) << described;
  EXPECT_NE(described.find("gain_only_when_degenerate = true"), std::string::npos) << described;
  EXPECT_FALSE(ParseTrainCommand({"--run-dir", "x", "--gain-deadzone", "-1"}).ok());
}

// A recipe file is the flags it lists (key = flag without "--"); the command line overrides it;
// a key that is not a flag, a switch given a value, or the run folder inside a recipe is an
// error naming the key. The shipped recipe parses.
TEST(TrainSmokeTest, ARecipeIsTheFlagsItListsAndTheCommandLineOverridesIt) {
  auto flags = RecipeFlags(
      "seed = 7\nregret-log = true\ngain-when-degenerate = false\nlr = 0.001\n"
      "stage1-scenes = [\"a\", \"b\"]\nnormalization = \"minor-axis-scale\"\n",
      "r.toml");
  ASSERT_TRUE(flags.ok()) << flags.error().message;
  const std::vector<std::string> expected = {"--seed",
                                             "7",
                                             "--regret-log",
                                             "--lr",
                                             "0.001",
                                             "--stage1-scenes",
                                             "a,b",
                                             "--normalization",
                                             "minor-axis-scale"};
  std::vector<std::string> sorted = *flags;
  EXPECT_EQ(sorted.size(), expected.size());
  for (const std::string& f : expected) {
    EXPECT_NE(std::find(sorted.begin(), sorted.end(), f), sorted.end()) << f;
  }
  for (const auto& [text, key] :
       {std::pair{"regret-log = 3\n", "regret-log"}, std::pair{"seed = true\n", "seed"},
        std::pair{"run-dir = \"x\"\n", "run-dir"},
        std::pair{"stage1-scenes = [1]\n", "stage1-scenes"}}) {
    auto bad = RecipeFlags(text, "r.toml");
    ASSERT_FALSE(bad.ok()) << text;
    EXPECT_NE(bad.error().message.find(key), std::string::npos) << bad.error().message;
  }
  const std::string dir = ::testing::TempDir() + "/recipe";
  std::filesystem::create_directories(dir);
  { std::ofstream(dir + "/r.toml") << "seed = 7\nlr = 0.001\nbogus = 1\n"; }
  auto unknown = ParseTrainCommand({"--run-dir", "x", "--recipe", dir + "/r.toml"});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("--bogus"), std::string::npos) << unknown.error().message;
  { std::ofstream(dir + "/r.toml") << "seed = 7\nlr = 0.001\n"; }
  auto overridden =
      ParseTrainCommand({"--run-dir", "x", "--recipe", dir + "/r.toml", "--seed", "9"});
  ASSERT_TRUE(overridden.ok()) << overridden.error().message;
  EXPECT_EQ(overridden->config.seed, 9U);
  EXPECT_EQ(overridden->config.ppo.learning_rate, 0.001);
  auto shipped =
      ParseTrainCommand({"--run-dir", "x", "--recipe",
                         std::string(SourceDirectory()) + "/nn/train/shipped-recipe.toml"});
  ASSERT_TRUE(shipped.ok()) << shipped.error().message;
  EXPECT_TRUE(shipped->config.environment.reward.regret_log);
}

// The optimiser steps of every batch, from updates.csv's last column.
std::vector<int> MinibatchesPerBatch(const std::string& run_dir) {
  std::ifstream in(run_dir + "/updates.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.substr(line.rfind(',') + 1), "minibatches");
  std::vector<int> steps;
  while (std::getline(in, line)) steps.push_back(std::stoi(line.substr(line.rfind(',') + 1)));
  return steps;
}

TEST(TrainSmokeTest, ATargetKlStopsABatchBeforeThePolicyMovesFurther) {
  const std::string scenario = testing::WriteTinyScenario("kl");
  TrainConfig config = TinyConfig(RunDir("kl-off"), scenario);
  config.stages[0].episodes = 4;  // two batches of 40 transitions: one minibatch per epoch
  ASSERT_TRUE(Train(config).ok());
  EXPECT_EQ(MinibatchesPerBatch(config.run_dir), (std::vector<int>{5, 5}));  // every epoch
  std::filesystem::remove_all(config.run_dir);
  // The first minibatch is the old policy itself (KL 0); after its step any change passes
  // 1.5 × 1e-12, so every batch stops after one step.
  config.run_dir = RunDir("kl-on");
  config.ppo.target_kl = 1e-12;
  ASSERT_TRUE(Train(config).ok());
  EXPECT_EQ(MinibatchesPerBatch(config.run_dir), (std::vector<int>{1, 1}));
  std::filesystem::remove_all(config.run_dir);

  auto parsed = ParseTrainCommand(
      {"--run-dir", "x", "--target-kl", "0.02", "--beta-error", "1", "--error-scale", "2"});
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_EQ(parsed->config.ppo.target_kl, 0.02);
  const std::string described = DescribeTrainConfig(*parsed);
  EXPECT_NE(described.find("target_kl = 0.02"), std::string::npos) << described;
  EXPECT_NE(described.find("beta_error = 1"), std::string::npos) << described;
  EXPECT_NE(described.find("error_scale_m = 2"), std::string::npos) << described;
  EXPECT_FALSE(ParseTrainCommand({"--run-dir", "x", "--target-kl", "-1"}).ok());
  EXPECT_FALSE(ParseTrainCommand({"--run-dir", "x", "--error-scale", "0"}).ok());
  auto regret =
      ParseTrainCommand({"--run-dir", "x", "--beta-regret", "1.5", "--regret-scale", "0.02"});
  ASSERT_TRUE(regret.ok()) << regret.error().message;
  EXPECT_EQ(regret->config.environment.reward.beta_regret, 1.5);
  EXPECT_NE(DescribeTrainConfig(*regret).find("regret_scale_m = 0.02"), std::string::npos);
  EXPECT_FALSE(ParseTrainCommand({"--run-dir", "x", "--regret-scale", "0"}).ok());
  auto bound = ParseTrainCommand({"--run-dir", "x", "--logit-bound", "4.6"});
  ASSERT_TRUE(bound.ok()) << bound.error().message;
  EXPECT_EQ(bound->config.ppo.logit_bound, 4.6);
  EXPECT_NE(DescribeTrainConfig(*bound).find("logit_bound = 4.6"), std::string::npos);
  EXPECT_FALSE(ParseTrainCommand({"--run-dir", "x", "--logit-bound", "-1"}).ok());
  auto gated = ParseTrainCommand({"--run-dir", "x", "--cost-when-not-degenerate"});
  ASSERT_TRUE(gated.ok()) << gated.error().message;
  EXPECT_TRUE(gated->config.environment.reward.cost_only_when_not_degenerate);
  EXPECT_NE(DescribeTrainConfig(*gated).find("cost_only_when_not_degenerate = true"),
            std::string::npos);
  auto log_regret = ParseTrainCommand({"--run-dir", "x", "--regret-log"});
  ASSERT_TRUE(log_regret.ok()) << log_regret.error().message;
  EXPECT_TRUE(log_regret->config.environment.reward.regret_log);
  EXPECT_NE(DescribeTrainConfig(*log_regret).find("regret_log = true"), std::string::npos);
  auto stage2_lr = ParseTrainCommand({"--run-dir", "x", "--stage2-lr", "0.0005"});
  ASSERT_TRUE(stage2_lr.ok()) << stage2_lr.error().message;
  ASSERT_EQ(stage2_lr->config.stages.size(), 2U);
  EXPECT_EQ(stage2_lr->config.stages[0].learning_rate, 0.0);  // stage 1 keeps --lr
  EXPECT_EQ(stage2_lr->config.stages[1].learning_rate, 0.0005);
  EXPECT_NE(DescribeTrainConfig(*stage2_lr).find("learning_rate = 0.0005"), std::string::npos);
  EXPECT_FALSE(ParseTrainCommand({"--run-dir", "x", "--stage2-lr", "-1"}).ok());
  auto groups = ParseTrainCommand({"--run-dir", "x", "--advantage-groups", "label"});
  ASSERT_TRUE(groups.ok()) << groups.error().message;
  EXPECT_EQ(groups->config.ppo.advantage_groups, AdvantageGroups::kLabel);
  EXPECT_NE(DescribeTrainConfig(*groups).find("advantage_groups = \"label\""), std::string::npos);
  EXPECT_EQ(ParseTrainCommand({"--run-dir", "x"})->config.ppo.advantage_groups,
            AdvantageGroups::kBatch);
  auto bad_groups = ParseTrainCommand({"--run-dir", "x", "--advantage-groups", "episode"});
  ASSERT_FALSE(bad_groups.ok());
  EXPECT_NE(bad_groups.error().message.find("--advantage-groups"), std::string::npos);
}

// Per-group normalisation: a group of large advantages and one of small ones each come out with
// mean 0 and deviation 1 (so the small one is not drowned), one group is the batch
// normalisation, and a group of equal advantages carries no signal.
TEST(TrainSmokeTest, AdvantagesAreNormalisedWithinTheirGroup) {
  const std::vector<double> advantage = {10.0, -10.0, 30.0, 0.1, -0.1, 0.3, 5.0, 5.0};
  const std::vector<int> group = {1, 1, 1, 0, 0, 0, 4, 4};
  const std::vector<float> out = NormalizeAdvantagesPerGroup(advantage, group);
  ASSERT_EQ(out.size(), advantage.size());
  for (const int g : {0, 1}) {
    double sum = 0.0, sum_squares = 0.0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (group[i] != g) continue;
      const auto value = static_cast<double>(out[i]);
      sum += value;
      sum_squares += value * value;
    }
    EXPECT_NEAR(sum / 3.0, 0.0, 1e-5) << g;
    EXPECT_NEAR(sum_squares / 3.0, 1.0, 1e-4) << g;
  }
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(out[i], out[i + 3], 1e-4);  // same shape
  EXPECT_EQ(out[6], 0.0F);
  EXPECT_EQ(out[7], 0.0F);
  const std::vector<float> one = NormalizeAdvantagesPerGroup(advantage, std::vector<int>(8, 0));
  EXPECT_GT(one[2], 1.0F);
  EXPECT_LT(std::abs(one[5] - one[4]), 0.05F);  // one batch normalisation: the small ones flatten
}

TEST(TrainSmokeTest, TheNormalisationIsAnOptionAndTheRunRemembersIt) {
  auto fixed = ParseTrainCommand({"--run-dir", "x"});
  ASSERT_TRUE(fixed.ok());
  EXPECT_EQ(fixed->config.environment.normalization.id, nn::kFixedScaleNormalization);
  EXPECT_EQ(fixed->config.environment.normalization.scale_per_m, nn::kDefaultInputScalePerM);
  auto cloud = ParseTrainCommand({"--run-dir", "x", "--normalization", "cloud-scale"});
  ASSERT_TRUE(cloud.ok()) << cloud.error().message;
  EXPECT_EQ(cloud->config.environment.normalization.id, nn::kCloudScaleNormalization);
  EXPECT_EQ(cloud->config.environment.normalization.scale_per_m, nn::kDefaultCloudScaleMaxPerM);
  auto scaled = ParseTrainCommand(
      {"--run-dir", "x", "--input-scale", "250", "--normalization", "cloud-scale"});
  ASSERT_TRUE(scaled.ok());
  EXPECT_EQ(scaled->config.environment.normalization.scale_per_m, 250.0F);
  auto minor = ParseTrainCommand({"--run-dir", "x", "--normalization", "minor-axis-scale"});
  ASSERT_TRUE(minor.ok()) << minor.error().message;
  EXPECT_EQ(minor->config.environment.normalization.id, nn::kMinorAxisScaleNormalization);
  EXPECT_EQ(minor->config.environment.normalization.scale_per_m, nn::kDefaultCloudScaleMaxPerM);
  auto bad = ParseTrainCommand({"--run-dir", "x", "--normalization", "unit"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("--normalization"), std::string::npos);
  EXPECT_FALSE(ParseTrainCommand({"--run-dir", "x", "--input-scale", "0"}).ok());

  // doa-train export reads the normalisation back from the run's config.toml.
  auto back = NormalizationFromRunConfig(DescribeTrainConfig(*scaled));
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->id, nn::kCloudScaleNormalization);
  EXPECT_EQ(back->scale_per_m, 250.0F);
  auto legacy = NormalizationFromRunConfig("seed = 1\ninput_scale_per_m = 10\n");
  ASSERT_TRUE(legacy.ok());  // a run from before the key: fixed scale
  EXPECT_EQ(legacy->id, nn::kFixedScaleNormalization);
  auto broken = NormalizationFromRunConfig("normalization = \"unit\"\n");
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().message.find("config.toml"), std::string::npos);
}

// The separability probe fits the network to the labels of a room and a corridor: the fitted
// episodes must be told apart (the two scenes differ in every update), the held-out ones are
// scored, and labels of one class only are an error, not a meaningless fit.
TEST(TrainSmokeTest, TheProbeFitsTheLabelsOfARoomAndACorridor) {
  ProbeOptions options;
  options.train_scenes = {testing::WriteTinyScenario("probe"), testing::WriteTinyCorridor("probe")};
  options.test_scenes = {};
  options.actions = {0.5};
  options.episodes = 2;
  options.environment.episode_steps = 12;
  options.epochs = 60;
  options.workers = 2;
  options.quiet = true;
  auto result = RunSeparabilityProbe(options);
  ASSERT_TRUE(result.ok()) << result.error().message;
  ASSERT_EQ(result->rows.size(), 4U);  // 2 scenes × (fit, held-out)
  EXPECT_LT(result->last_epoch_loss, result->first_epoch_loss);
  for (const ProbeRow& row : result->rows) {
    EXPECT_GT(row.states, 0) << row.scene;
    if (row.split == "fit") {
      EXPECT_GE(row.detection_ratio, 0.9) << row.scene;
    }
  }
  EXPECT_NE(FormatProbe(*result).find("held-out"), std::string::npos);
  options.train_scenes = {testing::WriteTinyScenario("probe-one-class")};
  auto one_class = RunSeparabilityProbe(options);
  ASSERT_FALSE(one_class.ok());
  EXPECT_NE(one_class.error().message.find("one class"), std::string::npos);
}

// The logit wall: a policy whose mean logit sits far beyond the bound (a ≈ 0 everywhere) is
// pulled back toward it by one batch, while without the wall an uninformative batch (every
// reward 0) leaves it near where it was.
TEST(TrainSmokeTest, TheLogitBoundPullsASaturatedPolicyBack) {
  auto logit_after_update = [](double bound) {
    torch::manual_seed(7);
    nn::DoaNet net;
    {
      torch::NoGradGuard no_grad;
      net->pol2->bias.fill_(-20.0);
    }
    EpisodeRecord episode;
    for (int i = 0; i < 40; ++i) {
      Transition t;
      t.observation.current.values.fill(0.01F * static_cast<float>(i));
      t.observation.previous = t.observation.current;
      t.u = -20.0F;
      t.mu = -20.0F;
      episode.transitions.push_back(t);
    }
    PpoConfig config;
    config.logit_bound = bound;
    config.minibatch = 20;
    PpoLearner learner(net, nn::DoaNet{nullptr}, config, net->parameters());
    const double before =
        net->forward(StackObservations({&episode.transitions[0].observation})).logit.item<double>();
    learner.Update({episode}, 0.5, 1);
    torch::NoGradGuard no_grad;
    const double after =
        net->forward(StackObservations({&episode.transitions[0].observation})).logit.item<double>();
    return after - before;
  };
  const double with_wall = logit_after_update(4.6);
  const double without_wall = logit_after_update(0.0);
  EXPECT_GT(with_wall, 0.05);  // 20 Adam steps of lr 0.002 on every layer toward the wall
  EXPECT_GT(with_wall, 5.0 * std::abs(without_wall));
}

}  // namespace
}  // namespace doa::train
