// doa-train: trains the DOA agent with PPO against our filter in our simulator and exports the
// robot's weights files (nn/train/README.md).
//   doa-train train --run-dir DIR [options]          (doa-train train --help)
//   doa-train export --run-dir DIR --out DIR         the final policy → .doaw + parity check
//   doa-train parity --weights FILE --states FILE    torch vs float vs fixed engine
//   doa-train reward-check [--scenario A,B] [--a 0,0.5,0.9] [--episodes N] [--reward KIND]
//   doa-train probe [--train-scenes A,B] [--test-scenes A,B] ...   can the network separate
//                                                    the labels at all (a diagnostic fit)
#include <fmt/format.h>
#include <torch/torch.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/comma_list.h"
#include "common/command_line.h"
#include "nn/train/export.h"
#include "nn/train/reward_check.h"
#include "nn/train/separability_probe.h"
#include "nn/train/train_options.h"
#include "nn/train/trainer.h"
#include "slam/filter_config_toml.h"

namespace {

using doa::Result;
using doa::Status;

int Fail(const std::string& message) {
  std::fprintf(stderr, "doa-train: %s\n", message.c_str());
  return 1;
}

Result<std::string> ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return doa::Error{path + ": cannot open (was the run written by doa-train train?)"};
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

int Export(const std::string& model_path, const std::string& states_path,
           const doa::nn::InputNormalization& normalization, const std::string& out_dir) {
  torch::set_num_threads(1);
  doa::nn::DoaNet net;
  try {
    torch::load(net, model_path);
  } catch (const std::exception& e) {
    return Fail(model_path + ": cannot load the policy: " + e.what());
  }
  auto states = doa::train::ReadRecordedStates(states_path);
  if (!states) return Fail(states.error().message);
  auto result = doa::train::ExportPolicy(*net, *states, normalization, out_dir);
  if (!result) return Fail(result.error().message);
  std::printf("%s\n%s\n", doa::train::FormatParity(result->float_parity).c_str(),
              doa::train::FormatParity(result->f16_parity).c_str());
  return 0;
}

int Train(const doa::train::TrainCommand& command) {
  const doa::train::TrainConfig& config = command.config;
  std::filesystem::create_directories(config.run_dir);
  // The filter's operating point this run trains at: the shipped weights must have been trained
  // at the shipped config's (tests/nn/operating_point_test.cc). A resumed run must not change it.
  const std::string operating_point = "# The [slam] settings this run trained at (from " +
                                      command.operating_point_path + ")\n" +
                                      doa::slam::FormatFilterConfigToml(config.environment.filter);
  const std::string operating_point_path = config.run_dir + "/operating-point.toml";
  if (config.resume && std::filesystem::exists(operating_point_path)) {
    std::ifstream in(operating_point_path);
    std::stringstream before;
    before << in.rdbuf();
    if (before.str() != operating_point) {
      return Fail(operating_point_path + ": the run was started at another operating point (" +
                  command.operating_point_path + " changed since); start a new run");
    }
  }
  for (const auto& [name, text] :
       {std::pair{std::string("/config.toml"), doa::train::DescribeTrainConfig(command)},
        std::pair{std::string("/operating-point.toml"), operating_point}}) {
    if (Status s = doa::WriteFileAtomically(config.run_dir + name, text); !s.ok()) {
      return Fail(s.error().message);
    }
  }
  if (Status s = doa::train::Train(config); !s.ok()) return Fail(s.error().message);
  if (!command.export_dir.empty()) {
    return Export(config.run_dir + "/final/model.pt", config.run_dir + "/final/states.bin",
                  config.environment.normalization, command.export_dir);
  }
  return 0;
}

int ExportRun(const std::string& run_dir, const std::string& out_dir) {
  // The normalisation the policy was trained with is the run's, not a flag that could disagree.
  auto config_text = ReadText(run_dir + "/config.toml");
  if (!config_text) return Fail("export: " + config_text.error().message);
  auto normalization = doa::train::NormalizationFromRunConfig(*config_text);
  if (!normalization) return Fail("export: " + run_dir + "/" + normalization.error().message);
  return Export(run_dir + "/final/model.pt", run_dir + "/final/states.bin", *normalization,
                out_dir);
}

int Parity(const std::string& weights, const std::string& states_path) {
  torch::set_num_threads(1);
  auto states = doa::train::ReadRecordedStates(states_path);
  if (!states) return Fail(states.error().message);
  auto parity = doa::train::CheckParity(weights, *states);
  if (!parity) return Fail(parity.error().message);
  std::printf("%s\n", doa::train::FormatParity(*parity).c_str());
  return parity->ok ? 0 : 1;
}

int RewardCheck(doa::train::RewardCheckOptions o, const std::string& reward_kind) {
  using namespace doa::train;
  // The reward a training command with the same flags would use; privileged unless --reward.
  Result<RewardKind> kind = ParseRewardKind(reward_kind.empty() ? "privileged" : reward_kind);
  if (!kind) return Fail("reward-check: --reward: " + kind.error().message);
  o.environment.reward.kind = *kind;
  if (Status s = ValidateRewardConfig(o.environment.reward); !s.ok()) {
    return Fail("reward-check: " + s.error().message);
  }
  auto rows = RunRewardCheck(o);
  if (!rows) return Fail(rows.error().message);
  std::fputs(FormatRewardCheck(*rows).c_str(), stdout);
  return 0;
}

int Probe(doa::train::ProbeOptions o, const std::string& normalization, bool input_scale_given) {
  using namespace doa::train;
  auto id = doa::nn::ParseNormalizationName(normalization);
  if (!id) return Fail("probe: --normalization: " + id.error().message);
  o.environment.normalization.id = *id;
  if (!input_scale_given && o.environment.normalization.id != doa::nn::kFixedScaleNormalization) {
    o.environment.normalization.scale_per_m = doa::nn::kDefaultCloudScaleMaxPerM;
  }
  if (Status s = doa::nn::ValidateNormalization(o.environment.normalization); !s.ok()) {
    return Fail("probe: " + s.error().message);
  }
  auto result = RunSeparabilityProbe(o);
  if (!result) return Fail(result.error().message);
  std::fputs(FormatProbe(*result).c_str(), stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace doa::train;
  CLI::App app{
      "Trains the DOA agent with PPO against the filter in the simulator and exports "
      "the robot's weights files (nn/train/README.md).",
      "doa-train"};
  doa::cli::SetUsage(
      app, {"doa-train train --run-dir DIR [--recipe FILE] [options]   (doa-train train --help)",
            "doa-train export --run-dir DIR --out DIR",
            "doa-train parity --weights FILE.doaw --states FILE",
            "doa-train reward-check [--scenario A,B] [--a 0,0.5,0.9] [--episodes N] [--steps N] "
            "[reward flags of doa-train train; default privileged]",
            "doa-train probe [--train-scenes A,B] [--test-scenes A,B] ...   (doa-train probe "
            "--help)"});
  app.require_subcommand(1);

  CLI::App* train = app.add_subcommand("train", "PPO training of the agent (the paper's method)");
  const TrainFlags train_flags(*train);

  std::string run_dir, out_dir;
  CLI::App* export_run =
      app.add_subcommand("export",
                         "A run's final policy as .doaw + parity check (its normalisation from its "
                         "config.toml)");
  export_run->add_option("--run-dir", run_dir, "the run folder (doa-train train)")->required();
  export_run->add_option("--out", out_dir, "where the .doaw files and parity.txt go")->required();

  std::string weights, states;
  CLI::App* parity =
      app.add_subcommand("parity", "torch vs float vs fixed engine on recorded states");
  parity->add_option("--weights", weights, "the network (.doaw)")->required();
  parity->add_option("--states", states, "recorded states (a run's final/states.bin)")->required();

  RewardCheckOptions check;
  check.scenarios = {"train-warehouse", "train-corridor-40m", "train-corridor-bend"};
  std::string check_scenes = "train-warehouse,train-corridor-40m,train-corridor-bend";
  std::string check_reward;
  CLI::App* reward_check =
      app.add_subcommand("reward-check",
                         "Does the reward carry information about a? The same episodes at constant "
                         "actions, each term of the reward per action");
  reward_check->add_option("--scenario", check_scenes, "comma-separated scenarios")
      ->capture_default_str();
  reward_check->add_option("--a", check.actions, "the constant actions, comma-separated")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 1.0));
  reward_check->add_option("--episodes", check.episodes, "per scenario")->capture_default_str();
  reward_check->add_option("--steps", check.environment.episode_steps, "updates per episode")
      ->capture_default_str();
  reward_check->add_option("--seed", check.seed, "episode seed")->capture_default_str();
  AddRewardOptions(*reward_check, check.environment.reward, check_reward);

  ProbeOptions probe_options;
  probe_options.environment.reward.kind = RewardKind::kPrivileged;
  std::string train_scenes, test_scenes;
  std::string normalization = "fixed-scale";
  std::string init, init_frozen;
  CLI::App* probe = app.add_subcommand(
      "probe",
      "Fits the network to the simulator's degeneracy labels: a diagnostic of the "
      "input, not a way to train the agent (nn/train/README.md)");
  probe->add_option("--train-scenes", train_scenes,
                    "fitted (even episodes) and held out (odd episodes); default "
                    "train-warehouse,train-corridor-40m,train-corridor-bend,"
                    "train-corridor-smooth-45m");
  probe->add_option("--test-scenes", test_scenes,
                    "never fitted (default eval-corridor-featureless-60m,eval-office)");
  probe
      ->add_option("--a", probe_options.actions,
                   "constant actions the episodes are driven with (default 0.1,0.5,0.9)")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 1.0));
  probe->add_option("--episodes", probe_options.episodes, "per scene and action (at least 2)")
      ->capture_default_str();
  probe->add_option("--steps", probe_options.environment.episode_steps, "updates per episode")
      ->capture_default_str();
  probe->add_option("--normalization", normalization, "fixed-scale|cloud-scale|minor-axis-scale")
      ->capture_default_str();
  CLI::Option* input_scale = probe->add_option(
      "--input-scale", probe_options.environment.normalization.scale_per_m, "as doa-train train");
  probe->add_option("--epochs", probe_options.epochs, "the fit's epochs (Adam, minibatches of 200)")
      ->capture_default_str();
  probe->add_option("--lr", probe_options.learning_rate, "the fit's learning rate")
      ->capture_default_str();
  CLI::Option* init_option =
      probe->add_option("--init", init, "start from a run's model (all layers fitted)")
          ->type_name("MODEL.pt");
  probe
      ->add_option("--init-frozen", init_frozen,
                   "start from a run's model, backbone frozen (what stage 2 can move)")
      ->type_name("MODEL.pt")
      ->excludes(init_option);
  probe->add_option("--seed", probe_options.seed, "random seed")->capture_default_str();
  probe->add_option("--workers", probe_options.workers, "parallel environments")
      ->capture_default_str();

  // `doa-train train --recipe FILE`: the recipe's flags first, so that the command line's win.
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && args[0] == "train") {
    auto expanded = ExpandRecipes({args.begin() + 1, args.end()});
    if (!expanded) return doa::cli::UsageError(*train, expanded.error().message);
    args.resize(1);
    args.insert(args.end(), expanded->begin(), expanded->end());
  }
  if (std::optional<int> code = doa::cli::Parse(app, args)) return *code;

  return doa::cli::RunGiven({{train,
                              [&] {
                                Result<TrainCommand> command = train_flags.Finish();
                                if (!command)
                                  return doa::cli::UsageError(*train, command.error().message);
                                return Train(*command);
                              }},
                             {export_run, [&] { return ExportRun(run_dir, out_dir); }},
                             {parity, [&] { return Parity(weights, states); }},
                             {reward_check,
                              [&] {
                                check.scenarios = doa::SplitCommaList(check_scenes);
                                return RewardCheck(check, check_reward);
                              }},
                             {probe, [&] {
                                if (!train_scenes.empty())
                                  probe_options.train_scenes = doa::SplitCommaList(train_scenes);
                                if (!test_scenes.empty())
                                  probe_options.test_scenes = doa::SplitCommaList(test_scenes);
                                probe_options.init_model = init_frozen.empty() ? init : init_frozen;
                                probe_options.freeze_backbone = !init_frozen.empty();
                                return Probe(probe_options, normalization,
                                             input_scale->count() > 0);
                              }}});
}
