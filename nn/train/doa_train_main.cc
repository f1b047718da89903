// doa-train: trains the DOA agent with PPO against our filter in our simulator and exports the
// robot's weights files (nn/train/README.md).
//   doa-train train --run-dir DIR [options]          (doa-train train --help)
//   doa-train export --run-dir DIR --out DIR         the final policy → .doaw + parity check
//   doa-train parity --weights FILE --states FILE    torch vs float vs fixed engine
//   doa-train reward-check [--scenario A,B] [--a 0,0.5,0.9] [--episodes N] [--reward KIND]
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
#include "nn/train/train_options.h"
#include "nn/train/trainer.h"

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
  if (Status s = doa::WriteFileAtomically(config.run_dir + "/config.toml",
                                          doa::train::DescribeTrainConfig(*command));
      !s.ok()) {
    return Fail(s.error().message);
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
  o.environment.reward.kind = RewardKind::kPrivileged;
  auto pairs = Pairs(Args(argc, argv),
                     {"--scenario", "--a", "--episodes", "--steps", "--beam-step", "--seed"});
  if (!pairs) return Fail("reward-check: " + pairs.error().message);
  try {
    for (const auto& [flag, v] : *pairs) {
      if (flag == "--scenario") {
        o.scenarios = doa::SplitCommaList(v);
      } else if (flag == "--a") {
        o.actions.clear();
        for (const std::string& s : doa::SplitCommaList(v)) o.actions.push_back(std::stod(s));
      } else if (flag == "--episodes") {
        o.episodes = std::stoi(v);
      } else if (flag == "--steps") {
        o.environment.episode_steps = std::stoi(v);
      } else if (flag == "--beam-step") {
        o.environment.filter.beam_step = std::stoi(v);
        o.environment.filter.register_beam_step = std::stoi(v);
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

}  // namespace

int main(int argc, char** argv) {
  const std::string command = argc > 1 ? argv[1] : "";
  if (command == "train") return TrainCommand(argc, argv);
  if (command == "export") return ExportCommand(argc, argv);
  if (command == "parity") return ParityCommand(argc, argv);
  if (command == "reward-check") return RewardCheckCommand(argc, argv);
  std::fputs(
      "usage: doa-train train --run-dir DIR [options]     (doa-train train --help)\n"
      "       doa-train export --run-dir DIR --out DIR\n"
      "       doa-train parity --weights FILE.doaw --states FILE\n"
      "       doa-train reward-check [--scenario A,B] [--a 0,0.5,0.9] [--episodes N] [--steps N]\n",
      stderr);
  return 2;
}
