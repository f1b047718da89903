// doa-train's command line: every training setting as a flag with the paper's default, the
// ablation presets E1–E6 (paper Section VI-B), and the echo of a configuration that goes into
// the run folder and the model manifest.
#pragma once

#include <string>
#include <vector>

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
  bool help = false;
};

std::string TrainUsage();
// argv after "train". --recipe FILE is expanded by RecipeFlags first.
Result<TrainCommand> ParseTrainCommand(const std::vector<std::string>& args);
// A recipe file as the flags it stands for (the key is the flag without "--"; true/false for
// the switches, a list of strings for the scene lists). An error names the key.
Result<std::vector<std::string>> RecipeFlags(const std::string& toml_text,
                                             const std::string& source);
// True for the flags ParseTrainCommand takes without a value (--resume, --quiet, the reward
// switches, --help): what a tool forwarding train flags needs to split its argv.
bool IsTrainSwitch(const std::string& flag);
// Every setting, one `key = value` a line (TOML), for config.txt and the manifest.
std::string DescribeTrainConfig(const TrainCommand& command);
// The input normalisation a run was trained with, from its config.toml text (what
// DescribeTrainConfig wrote). A run written before the key existed is fixed-scale.
Result<nn::InputNormalization> NormalizationFromRunConfig(const std::string& config_toml);

}  // namespace doa::train
