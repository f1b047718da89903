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

std::vector<std::string> Args(int argc, char** argv) {
  return std::vector<std::string>(argv + 2, argv + argc);
}

// --flag value pairs; an error names an unknown or valueless flag.
Result<std::vector<std::pair<std::string, std::string>>> Pairs(
    const std::vector<std::string>& args, const std::vector<std::string>& known) {
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t i = 0; i < args.size(); i += 2) {
    if (std::find(known.begin(), known.end(), args[i]) == known.end()) {
      return doa::Error{"unknown option " + args[i]};
    }
    if (i + 1 >= args.size()) return doa::Error{args[i] + " needs a value"};
    out.emplace_back(args[i], args[i + 1]);
  }
  return out;
}

// "0,0.5,0.9" → numbers; std::stod's exception reaches the caller's bad-value message.
std::vector<double> NumberList(const std::string& text) {
  std::vector<double> out;
  for (const std::string& s : doa::SplitCommaList(text)) out.push_back(std::stod(s));
  return out;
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

int TrainCommand(int argc, char** argv) {
  auto command = doa::train::ParseTrainCommand(Args(argc, argv));
  if (!command) {
    std::fprintf(stderr, "doa-train train: %s\n\n%s", command.error().message.c_str(),
                 doa::train::TrainUsage().c_str());
    return 2;
  }
  if (command->help) {
    std::fputs(doa::train::TrainUsage().c_str(), stdout);
    return 0;
  }
  const doa::train::TrainConfig& config = command->config;
  std::filesystem::create_directories(config.run_dir);
  // The filter's operating point this run trains at: the shipped weights must have been trained
  // at the shipped config's (tests/nn/operating_point_test.cc). A resumed run must not change it.
  const std::string operating_point = "# The [slam] settings this run trained at (from " +
                                      command->operating_point_path + ")\n" +
                                      doa::slam::FormatFilterConfigToml(config.environment.filter);
  const std::string operating_point_path = config.run_dir + "/operating-point.toml";
  if (config.resume && std::filesystem::exists(operating_point_path)) {
    std::ifstream in(operating_point_path);
    std::stringstream before;
    before << in.rdbuf();
    if (before.str() != operating_point) {
      return Fail(operating_point_path + ": the run was started at another operating point (" +
                  command->operating_point_path + " changed since); start a new run");
    }
  }
  for (const auto& [name, text] :
       {std::pair{std::string("/config.toml"), doa::train::DescribeTrainConfig(*command)},
        std::pair{std::string("/operating-point.toml"), operating_point}}) {
    if (Status s = doa::WriteFileAtomically(config.run_dir + name, text); !s.ok()) {
      return Fail(s.error().message);
    }
  }
  if (Status s = doa::train::Train(config); !s.ok()) return Fail(s.error().message);
  if (!command->export_dir.empty()) {
    return Export(config.run_dir + "/final/model.pt", config.run_dir + "/final/states.bin",
                  config.environment.normalization, command->export_dir);
  }
  return 0;
}

int ExportCommand(int argc, char** argv) {
  auto pairs = Pairs(Args(argc, argv), {"--run-dir", "--out"});
  if (!pairs) return Fail("export: " + pairs.error().message);
  std::string run_dir, out_dir;
  for (const auto& [flag, value] : *pairs) {
    if (flag == "--run-dir") run_dir = value;
    if (flag == "--out") out_dir = value;
  }
  if (run_dir.empty() || out_dir.empty()) return Fail("export: --run-dir and --out are required");
  // The normalisation the policy was trained with is the run's, not a flag that could disagree.
  auto config_text = ReadText(run_dir + "/config.toml");
  if (!config_text) return Fail("export: " + config_text.error().message);
  auto normalization = doa::train::NormalizationFromRunConfig(*config_text);
  if (!normalization) return Fail("export: " + run_dir + "/" + normalization.error().message);
  return Export(run_dir + "/final/model.pt", run_dir + "/final/states.bin", *normalization,
                out_dir);
}

int ParityCommand(int argc, char** argv) {
  auto pairs = Pairs(Args(argc, argv), {"--weights", "--states"});
  if (!pairs) return Fail("parity: " + pairs.error().message);
  std::string weights, states_path;
  for (const auto& [flag, value] : *pairs) {
    if (flag == "--weights") weights = value;
    if (flag == "--states") states_path = value;
  }
  if (weights.empty() || states_path.empty()) {
    return Fail("parity: --weights and --states are required");
  }
  torch::set_num_threads(1);
  auto states = doa::train::ReadRecordedStates(states_path);
  if (!states) return Fail(states.error().message);
  auto parity = doa::train::CheckParity(weights, *states);
  if (!parity) return Fail(parity.error().message);
  std::printf("%s\n", doa::train::FormatParity(*parity).c_str());
  return parity->ok ? 0 : 1;
}

int RewardCheckCommand(int argc, char** argv) {
  using namespace doa::train;
  RewardCheckOptions o;
  o.scenarios = {"train-warehouse", "train-corridor-40m", "train-corridor-bend"};
  // Its own flags; every other one is a reward flag of `doa-train train` (parsed by that parser,
  // so the check sees exactly the reward a training command would use).
  const std::vector<std::string> own = {"--scenario", "--a", "--episodes", "--steps", "--seed"};
  std::vector<std::string> own_args, reward_args = {"--run-dir", "-"};
  const std::vector<std::string> args = Args(argc, argv);
  for (std::size_t i = 0; i < args.size(); ++i) {
    const bool is_own = std::find(own.begin(), own.end(), args[i]) != own.end();
    std::vector<std::string>& into = is_own ? own_args : reward_args;
    into.push_back(args[i]);
    if (!IsTrainSwitch(args[i]) && i + 1 < args.size()) into.push_back(args[++i]);
  }
  auto reward_command = ParseTrainCommand(reward_args);
  if (!reward_command) return Fail("reward-check: " + reward_command.error().message);
  o.environment.reward = reward_command->config.environment.reward;
  bool reward_given = false;
  for (const std::string& a : reward_args) reward_given = reward_given || a == "--reward";
  if (!reward_given) o.environment.reward.kind = RewardKind::kPrivileged;
  auto pairs = Pairs(own_args, own);
  if (!pairs) return Fail("reward-check: " + pairs.error().message);
  try {
    for (const auto& [flag, v] : *pairs) {
      if (flag == "--scenario") {
        o.scenarios = doa::SplitCommaList(v);
      } else if (flag == "--a") {
        o.actions = NumberList(v);
      } else if (flag == "--episodes") {
        o.episodes = std::stoi(v);
      } else if (flag == "--steps") {
        o.environment.episode_steps = std::stoi(v);
      } else if (flag == "--seed") {
        o.seed = std::stoull(v);
      }
    }
  } catch (const std::exception&) {
    return Fail("reward-check: a numeric option has a bad value");
  }
  auto rows = RunRewardCheck(o);
  if (!rows) return Fail(rows.error().message);
  std::fputs(FormatRewardCheck(*rows).c_str(), stdout);
  return 0;
}

constexpr const char* kProbeUsage =
    "usage: doa-train probe [options]   fit the network to the simulator's degeneracy labels\n"
    "  (a diagnostic of the input, not a way to train the agent; nn/train/README.md)\n"
    "  --train-scenes A,B     fitted (even episodes) and held out (odd episodes); default\n"
    "                         train-warehouse,train-corridor-40m,train-corridor-bend,\n"
    "                         train-corridor-smooth-45m\n"
    "  --test-scenes A,B      never fitted (default eval-corridor-featureless-60m,eval-office)\n"
    "  --a X,Y                constant actions the episodes are driven with (default 0.1,0.5,0.9)\n"
    "  --episodes N           per scene and action (default 2, at least 2)\n"
    "  --steps N              updates per episode (default 200)\n"
    "  --normalization NAME   fixed-scale|cloud-scale|minor-axis-scale (default fixed-scale)\n"
    "  --input-scale X        as doa-train train\n"
    "  --epochs N --lr X      the fit (default 40, 0.001; Adam, minibatches of 200)\n"
    "  --init MODEL.pt        start from a run's model (all layers fitted)\n"
    "  --init-frozen MODEL.pt start from a run's model, backbone frozen (what stage 2 can move)\n"
    "  --seed S --workers N   (default 1, 2)\n";

int ProbeCommand(int argc, char** argv) {
  using namespace doa::train;
  ProbeOptions o;
  o.environment.reward.kind = RewardKind::kPrivileged;
  const std::vector<std::string> args = Args(argc, argv);
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::fputs(kProbeUsage, stdout);
    return 0;
  }
  auto pairs = Pairs(args, {"--train-scenes", "--test-scenes", "--a", "--episodes", "--steps",
                            "--normalization", "--input-scale", "--epochs", "--lr", "--init",
                            "--init-frozen", "--seed", "--workers"});
  if (!pairs) return Fail("probe: " + pairs.error().message + "\n" + kProbeUsage);
  bool input_scale_given = false;
  try {
    for (const auto& [flag, v] : *pairs) {
      if (flag == "--train-scenes") {
        o.train_scenes = doa::SplitCommaList(v);
      } else if (flag == "--test-scenes") {
        o.test_scenes = doa::SplitCommaList(v);
      } else if (flag == "--a") {
        o.actions = NumberList(v);
      } else if (flag == "--episodes") {
        o.episodes = std::stoi(v);
      } else if (flag == "--steps") {
        o.environment.episode_steps = std::stoi(v);
      } else if (flag == "--normalization") {
        auto id = doa::nn::ParseNormalizationName(v);
        if (!id) return Fail("probe: --normalization: " + id.error().message);
        o.environment.normalization.id = *id;
      } else if (flag == "--input-scale") {
        o.environment.normalization.scale_per_m = std::stof(v);
        input_scale_given = true;
      } else if (flag == "--epochs") {
        o.epochs = std::stoi(v);
      } else if (flag == "--lr") {
        o.learning_rate = std::stod(v);
      } else if (flag == "--init" || flag == "--init-frozen") {
        o.init_model = v;
        o.freeze_backbone = flag == "--init-frozen";
      } else if (flag == "--seed") {
        o.seed = std::stoull(v);
      } else if (flag == "--workers") {
        o.workers = std::stoi(v);
      }
    }
  } catch (const std::exception&) {
    return Fail("probe: a numeric option has a bad value");
  }
  if (!input_scale_given && o.environment.normalization.id != doa::nn::kFixedScaleNormalization) {
    o.environment.normalization.scale_per_m = doa::nn::kDefaultCloudScaleMaxPerM;
  }
  for (double a : o.actions) {
    if (!(a >= 0.0 && a <= 1.0)) return Fail("probe: --a values must be in [0, 1]");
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
  const std::string command = argc > 1 ? argv[1] : "";
  if (command == "train") return TrainCommand(argc, argv);
  if (command == "export") return ExportCommand(argc, argv);
  if (command == "parity") return ParityCommand(argc, argv);
  if (command == "reward-check") return RewardCheckCommand(argc, argv);
  if (command == "probe") return ProbeCommand(argc, argv);
  std::fputs(
      "usage: doa-train train --run-dir DIR [options]     (doa-train train --help)\n"
      "       doa-train export --run-dir DIR --out DIR\n"
      "       doa-train parity --weights FILE.doaw --states FILE\n"
      "       doa-train reward-check [--scenario A,B] [--a 0,0.5,0.9] [--episodes N] [--steps N]\n"
      "                              [reward flags of doa-train train; default privileged]\n"
      "       doa-train probe [--train-scenes A,B] [--test-scenes A,B] ...  (doa-train probe "
      "--help)\n",
      stderr);
  return 2;
}
