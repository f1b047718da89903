// doa-train's command line (common/command_line.h): every training setting as a flag with the
// paper's default, the ablation presets E1–E6 (paper Section VI-B), recipe files, and the echo
// of a configuration that goes into the run folder and the model manifest.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/command_line.h"
#include "common/result.h"
#include "nn/engine/normalize.h"
#include "nn/train/trainer.h"
#include "slam/operating_point.h"

namespace doa::train {

struct TrainCommand {
  TrainConfig config;
  // Where config.environment.filter came from (--config; default the shipped config).
  std::string operating_point_path = slam::ShippedConfigPath();
  std::string ablation = "E1";
  std::string export_dir;  // export after training when set
};

// The reward's flags (--reward, --action-cost, ..., --regret-log) on `app`, into `reward`;
// `kind` receives --reward's text (empty when not given), which Finish-style code turns into
// reward.kind with ParseRewardKind.
void AddRewardOptions(CLI::App& app, RewardConfig& reward, std::string& kind);

// Every `doa-train train` option on `app`; after parsing, Finish() checks them and builds the
// command (an error names the flag). Holds the values the options write: it stays in place.
class TrainFlags {
 public:
  explicit TrainFlags(CLI::App& app);
  TrainFlags(const TrainFlags&) = delete;
  TrainFlags& operator=(const TrainFlags&) = delete;
  ~TrainFlags();

  Result<TrainCommand> Finish() const;

 private:
  struct Values;
  std::unique_ptr<Values> values_;
};

// The arguments with every `--recipe FILE` replaced by the flags its file stands for, put first
// so that the command line overrides them.
Result<std::vector<std::string>> ExpandRecipes(const std::vector<std::string>& args);

// argv after "train", parsed as doa-train train does (recipes, flags, checks).
Result<TrainCommand> ParseTrainCommand(const std::vector<std::string>& args);
// A recipe file as the flags it stands for (the key is the flag without "--"; true/false for
// the switches, a list of strings for the scene lists). An error names the key.
Result<std::vector<std::string>> RecipeFlags(const std::string& toml_text,
                                             const std::string& source);
// Every setting, one `key = value` a line (TOML), for config.txt and the manifest.
std::string DescribeTrainConfig(const TrainCommand& command);
// The input normalisation a run was trained with, from its config.toml text (what
// DescribeTrainConfig wrote). A run written before the key existed is fixed-scale.
Result<nn::InputNormalization> NormalizationFromRunConfig(const std::string& config_toml);

}  // namespace doa::train
