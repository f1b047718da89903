#include "nn/train/train_options.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "common/comma_list.h"
#include "nn/engine/normalize.h"
#include "slam/operating_point.h"

namespace doa::train {

std::string TrainUsage() {
  return R"(usage: doa-train train --run-dir DIR [--recipe FILE] [options]
  --recipe FILE            every option below as `key = value` lines of a TOML file (the key is
                           the flag without "--": seed = 1, regret-log = true, stage1-scenes =
                           ["a", "b"]); flags on the command line override it. make train uses
                           nn/train/shipped-recipe.toml
  --config FILE            the filter's operating point: the [slam] tables of this file
                           (default: config/doa-slamd.toml, what the robot runs)
  --run-dir DIR            episodes.csv, updates.csv, reward-curve.png, checkpoint/, final/,
                           config.toml (the options), operating-point.toml (the [slam] tables)
  --resume                 continue from DIR/checkpoint (same options)
  --export DIR             export the final policy to DIR (.doaw + parity check)
  --seed S                 run seed (default 1)
  --workers N              parallel environments (default 2)
  --ablation E1..E6        E1 policy+critic+transfer (default), E2 no transfer,
                           E3 no critic, E4 no critic and no transfer,
                           E5 transfer with backbone and neck frozen, E6 separate critic
  --stage1-episodes N      feature-rich stage (default 300)
  --stage2-episodes N      corridor stage (default 700; the paper: 1000 in all)
  --stage1-scenes A,B      default train-warehouse
  --stage2-lr X            Adam learning rate of stage 2 (default: --lr's)
  --stage2-scenes A,B      default train-corridor-40m,train-corridor-bend,train-corridor-40m,
                           train-warehouse (cycled)
  --episodes-per-iteration N  episodes per PPO batch (default 4)
  --steps N                time steps per episode (default 200)
  --reward paper|privileged   eq. (15) alone, or with the ground-truth gain (default paper)
  --action-cost X          privileged: cost per unit of a (default 0.05)
  --beta-gain X            privileged: weight of the ground-truth gain (default 1)
  --gain-scale M           privileged: tanh scale of the error gain, m (default 0.01)
  --gain-deadzone M        privileged: error gains below M earn nothing, larger ones are
                           shrunk by M (default 0)
  --gain-when-degenerate   privileged: the gain (and the regret) count only on updates the
                           simulator labels degenerate (neutral elsewhere; default: every update)
  --cost-when-not-degenerate   privileged: the action cost counts only on updates the simulator
                           labels not degenerate (default: every update)
  --beta-error X           privileged: weight of exp(-e / error-scale), e the cloud's absolute
                           ground-truth error (default 0: off; meant with --gae-lambda)
  --error-scale M          privileged: error at which that term falls to 1/e, m (default 1)
  --beta-regret X          privileged: weight of -tanh(rho / regret-scale), rho the kept cloud's
                           error minus the better of p_u's and p_z's (default 0: off)
  --regret-scale M         privileged: tanh scale of that regret, m (default 0.01)
  --regret-log             privileged: the regret is -ln(1 + max(rho, 0) / regret-scale) instead
                           of the tanh (its pull on a does not fade toward a = 1)
  --sigma-unit M           length unit of sigma_x^2 + sigma_y^2 in eq. (15) (default 0.1)
  --lr X --gamma X --clip X --epochs N --minibatch N --gae-lambda X   PPO (0.002 0.98 0.2 5 200 0)
  --target-kl X            stop a batch's epochs once a minibatch's approximate KL passes
                           1.5 X (default 0: off, every epoch runs)
  --logit-bound X          soft wall: the loss gains mean(relu(|mu| - X)^2) on the policy's
                           mean logit (default 0: off; 4.6 is a in [0.01, 0.99])
  --advantage-groups batch|scene|label   advantages normalised over the whole batch (default),
                           per scenario, or per simulator label (degenerate or not)
  --sigma-start X --sigma-end X   exploration sigma on the logit per stage (default 1.0 0.2)
  --normalization fixed-scale|cloud-scale|minor-axis-scale   network input normalisation
                           (nn/engine/normalize.h; default fixed-scale)
  --input-scale X          network input per metre: the scale (fixed-scale, default 10) or the
                           largest scale (cloud-scale, minor-axis-scale: default 1000)
  --checkpoint-every N     iterations between checkpoints (default 5)
  --max-iterations N       stop with a checkpoint after N iterations (resume later)
  --quiet                  no progress lines
)";
}

namespace {

template <class T>
Status ParseNumber(const std::string& flag, const std::string& text, T& out) {
  if constexpr (std::is_floating_point_v<T>) {
    try {
      std::size_t used = 0;
      const double v = std::stod(text, &used);
      if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
      out = static_cast<T>(v);
    } catch (const std::exception&) {
      return Error{fmt::format("{}: not a number: '{}'", flag, text)};
    }
  } else {
    const char* end = text.data() + text.size();
    auto [ptr, ec] = std::from_chars(text.data(), end, out);
    if (ec != std::errc() || ptr != end) {
      return Error{fmt::format("{}: not an integer: '{}'", flag, text)};
    }
  }
  return Status::Ok();
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "\"" : ", \"") + s + "\"";
  return "[" + out + "]";
}

}  // namespace

bool IsTrainSwitch(const std::string& flag) {
  // Keep in step with the value-less branches at the top of ParseTrainCommand's loop.
  for (const char* name : {"--help", "-h", "--resume", "--quiet", "--gain-when-degenerate",
                           "--cost-when-not-degenerate", "--regret-log"}) {
    if (flag == name) return true;
  }
  return false;
}

Result<std::vector<std::string>> RecipeFlags(const std::string& toml_text,
                                             const std::string& source) {
  toml::table table;
  try {
    table = toml::parse(toml_text, source);
  } catch (const toml::parse_error& err) {
    return Error{fmt::format("{}:{}: {}", source, err.source().begin.line, err.description())};
  }
  std::vector<std::string> flags;
  for (const auto& [key, node] : table) {
    const std::string flag = "--" + std::string(key.str());
    if (flag == "--recipe" || flag == "--run-dir" || flag == "--resume") {
      return Error{fmt::format("{}: {} belongs on the command line, not in a recipe", source,
                               std::string(key.str()))};
    }
    if (const auto b = node.value_exact<bool>()) {
      if (!IsTrainSwitch(flag)) {
        return Error{
            fmt::format("{}: {} takes a value, not true/false", source, std::string(key.str()))};
      }
      if (*b) flags.push_back(flag);
      continue;
    }
    if (IsTrainSwitch(flag)) {
      return Error{
          fmt::format("{}: {} is a switch: write true or false", source, std::string(key.str()))};
    }
    std::string value;
    if (const toml::array* list = node.as_array()) {
      for (const toml::node& item : *list) {
        const auto text = item.value_exact<std::string>();
        if (!text)
          return Error{fmt::format("{}: {} must list strings", source, std::string(key.str()))};
        value += (value.empty() ? "" : ",") + *text;
      }
    } else if (const auto text = node.value_exact<std::string>()) {
      value = *text;
    } else if (const auto i = node.value_exact<std::int64_t>()) {
      value = std::to_string(*i);
    } else if (const auto d = node.value_exact<double>()) {
      value = fmt::format("{}", *d);
    } else {
      return Error{
          fmt::format("{}: {} has a value of an unsupported type", source, std::string(key.str()))};
    }
    flags.push_back(flag);
    flags.push_back(value);
  }
  return flags;
}

Result<TrainCommand> ParseTrainCommand(const std::vector<std::string>& command_line) {
  // A recipe's flags come first so that the command line overrides them.
  std::vector<std::string> args;
  for (std::size_t i = 0; i < command_line.size(); ++i) {
    if (command_line[i] != "--recipe") continue;
    if (i + 1 >= command_line.size()) return Error{"--recipe needs a value"};
    const std::string& path = command_line[i + 1];
    std::ifstream in(path);
    if (!in) return Error{fmt::format("--recipe: {}: cannot open", path)};
    std::stringstream text;
    text << in.rdbuf();
    Result<std::vector<std::string>> flags = RecipeFlags(text.str(), path);
    if (!flags) return flags.error();
    args.insert(args.end(), flags->begin(), flags->end());
  }
  for (std::size_t i = 0; i < command_line.size(); ++i) {
    if (command_line[i] == "--recipe") {
      ++i;
      continue;
    }
    args.push_back(command_line[i]);
  }
  TrainCommand c;
  TrainConfig& t = c.config;
  bool input_scale_given = false;
  int stage1 = 300;
  int stage2 = 700;
  std::vector<std::string> scenes1 = {"train-warehouse"};
  std::vector<std::string> scenes2 = TransferStages(0, 0)[1].scenarios;
  double stage2_lr = 0.0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& flag = args[i];
    if (flag == "--help" || flag == "-h") {
      c.help = true;
      return c;
    }
    if (flag == "--resume") {
      t.resume = true;
      continue;
    }
    if (flag == "--quiet") {
      t.quiet = true;
      continue;
    }
    if (flag == "--gain-when-degenerate") {
      t.environment.reward.gain_only_when_degenerate = true;
      continue;
    }
    if (flag == "--cost-when-not-degenerate") {
      t.environment.reward.cost_only_when_not_degenerate = true;
      continue;
    }
    if (flag == "--regret-log") {
      t.environment.reward.regret_log = true;
      continue;
    }
    if (i + 1 >= args.size()) return Error{fmt::format("{} needs a value (or is unknown)", flag)};
    const std::string& v = args[++i];
    Status s = Status::Ok();
    if (flag == "--run-dir")
      t.run_dir = v;
    else if (flag == "--config") {
      Result<slam::FilterConfig> filter = slam::LoadOperatingPoint(v);
      if (!filter) return Error{"--config: " + filter.error().message};
      t.environment.filter = *filter;
      c.operating_point_path = v;
    } else if (flag == "--export")
      c.export_dir = v;
    else if (flag == "--seed")
      s = ParseNumber(flag, v, t.seed);
    else if (flag == "--workers")
      s = ParseNumber(flag, v, t.workers);
    else if (flag == "--ablation")
      c.ablation = v;
    else if (flag == "--stage1-episodes")
      s = ParseNumber(flag, v, stage1);
    else if (flag == "--stage2-episodes")
      s = ParseNumber(flag, v, stage2);
    else if (flag == "--stage1-scenes")
      scenes1 = doa::SplitCommaList(v);
    else if (flag == "--stage2-lr")
      s = ParseNumber(flag, v, stage2_lr);
    else if (flag == "--stage2-scenes")
      scenes2 = doa::SplitCommaList(v);
    else if (flag == "--episodes-per-iteration")
      s = ParseNumber(flag, v, t.episodes_per_iteration);
    else if (flag == "--steps")
      s = ParseNumber(flag, v, t.environment.episode_steps);
    else if (flag == "--reward") {
      Result<RewardKind> kind = ParseRewardKind(v);
      if (!kind) return Error{"--reward: " + kind.error().message};
      t.environment.reward.kind = *kind;
    } else if (flag == "--action-cost")
      s = ParseNumber(flag, v, t.environment.reward.action_cost);
    else if (flag == "--beta-gain")
      s = ParseNumber(flag, v, t.environment.reward.beta_gain);
    else if (flag == "--gain-scale")
      s = ParseNumber(flag, v, t.environment.reward.gain_scale_m);
    else if (flag == "--gain-deadzone")
      s = ParseNumber(flag, v, t.environment.reward.gain_deadzone_m);
    else if (flag == "--beta-error")
      s = ParseNumber(flag, v, t.environment.reward.beta_error);
    else if (flag == "--error-scale")
      s = ParseNumber(flag, v, t.environment.reward.error_scale_m);
    else if (flag == "--beta-regret")
      s = ParseNumber(flag, v, t.environment.reward.beta_regret);
    else if (flag == "--regret-scale")
      s = ParseNumber(flag, v, t.environment.reward.regret_scale_m);
    else if (flag == "--sigma-unit")
      s = ParseNumber(flag, v, t.environment.reward.sigma_unit_m);
    else if (flag == "--lr")
      s = ParseNumber(flag, v, t.ppo.learning_rate);
    else if (flag == "--gamma")
      s = ParseNumber(flag, v, t.ppo.gamma);
    else if (flag == "--clip")
      s = ParseNumber(flag, v, t.ppo.clip);
    else if (flag == "--epochs")
      s = ParseNumber(flag, v, t.ppo.epochs);
    else if (flag == "--minibatch")
      s = ParseNumber(flag, v, t.ppo.minibatch);
    else if (flag == "--gae-lambda")
      s = ParseNumber(flag, v, t.ppo.gae_lambda);
    else if (flag == "--target-kl")
      s = ParseNumber(flag, v, t.ppo.target_kl);
    else if (flag == "--logit-bound")
      s = ParseNumber(flag, v, t.ppo.logit_bound);
    else if (flag == "--advantage-groups") {
      if (!ParseAdvantageGroups(v, t.ppo.advantage_groups)) {
        return Error{
            fmt::format("--advantage-groups: expected batch, scene or label, got '{}'", v)};
      }
    } else if (flag == "--sigma-start")
      s = ParseNumber(flag, v, t.exploration.sigma_start);
    else if (flag == "--sigma-end")
      s = ParseNumber(flag, v, t.exploration.sigma_end);
    else if (flag == "--input-scale") {
      s = ParseNumber(flag, v, t.environment.normalization.scale_per_m);
      input_scale_given = true;
    } else if (flag == "--normalization") {
      Result<std::uint32_t> id = nn::ParseNormalizationName(v);
      if (!id) return Error{"--normalization: " + id.error().message};
      t.environment.normalization.id = *id;
    } else if (flag == "--checkpoint-every")
      s = ParseNumber(flag, v, t.checkpoint_every);
    else if (flag == "--max-iterations")
      s = ParseNumber(flag, v, t.max_iterations);
    else
      return Error{fmt::format("unknown option {}", flag)};
    if (!s.ok()) return s.error();
  }
  if (t.run_dir.empty()) return Error{"--run-dir is required"};
  if (!input_scale_given && (t.environment.normalization.id == nn::kCloudScaleNormalization ||
                             t.environment.normalization.id == nn::kMinorAxisScaleNormalization)) {
    t.environment.normalization.scale_per_m = nn::kDefaultCloudScaleMaxPerM;
  }
  if (Status s = nn::ValidateNormalization(t.environment.normalization); !s.ok()) {
    return Error{"--normalization/--input-scale: " + s.error().message};
  }
  if (t.workers < 1 || t.workers > 64) return Error{"--workers must be in 1..64"};
  if (stage1 < 0 || stage2 < 0) return Error{"stage episodes must be >= 0"};
  if (t.ppo.epochs < 1 || t.ppo.minibatch < 1)
    return Error{"--epochs and --minibatch must be >= 1"};
  if (!(t.ppo.gamma > 0.0 && t.ppo.gamma < 1.0)) return Error{"--gamma must be in (0, 1)"};
  if (!(t.ppo.gae_lambda >= 0.0 && t.ppo.gae_lambda <= 1.0))
    return Error{"--gae-lambda must be in [0, 1]"};
  if (!(t.ppo.learning_rate > 0.0)) return Error{"--lr must be > 0"};
  if (!(t.ppo.target_kl >= 0.0)) return Error{"--target-kl must be >= 0"};
  if (!(t.ppo.logit_bound >= 0.0)) return Error{"--logit-bound must be >= 0"};
  if (!(t.ppo.clip > 0.0)) return Error{"--clip must be > 0"};
  if (!(t.exploration.sigma_start > 0.0 && t.exploration.sigma_end > 0.0)) {
    return Error{"--sigma-start and --sigma-end must be > 0"};
  }
  if (t.checkpoint_every < 1) return Error{"--checkpoint-every must be >= 1"};
  if (t.max_iterations < 0) return Error{"--max-iterations must be >= 0"};
  if (Status s = ValidateRewardConfig(t.environment.reward); !s.ok()) return s.error();

  std::vector<StageConfig> stages = TransferStages(stage1, stage2);
  stages[0].scenarios = scenes1;
  stages[1].scenarios = scenes2;
  if (!(stage2_lr >= 0.0)) return Error{"--stage2-lr must be > 0 (or 0: --lr's)"};
  stages[1].learning_rate = stage2_lr;
  // Ablations (paper Fig. 4 / Table III): E1 policy + critic + transfer learning.
  if (c.ablation == "E1") {
  } else if (c.ablation == "E2") {  // policy + critic, trained directly in the corridor stage
    stages.erase(stages.begin());
    stages[0].freeze_backbone = false;
    stages[0].episodes = stage1 + stage2;
  } else if (c.ablation == "E3") {  // policy + transfer, no critic
    t.ppo.use_critic = false;
  } else if (c.ablation == "E4") {  // policy only
    t.ppo.use_critic = false;
    stages.erase(stages.begin());
    stages[0].freeze_backbone = false;
    stages[0].episodes = stage1 + stage2;
  } else if (c.ablation == "E5") {  // transfer with backbone and neck frozen
    stages[1].freeze_neck = true;
  } else if (c.ablation == "E6") {  // separate critic network
    t.separate_critic = true;
  } else {
    return Error{fmt::format("--ablation: expected E1..E6, got '{}'", c.ablation)};
  }
  for (const StageConfig& stage : stages) {
    if (stage.scenarios.empty()) return Error{fmt::format("stage {}: no scenes", stage.name)};
  }
  std::erase_if(stages, [](const StageConfig& s) { return s.episodes == 0; });
  if (stages.empty()) return Error{"no episodes to train"};
  t.stages = stages;
  return c;
}

Result<nn::InputNormalization> NormalizationFromRunConfig(const std::string& config_toml) {
  nn::InputNormalization normalization;
  std::size_t begin = 0;
  while (begin < config_toml.size()) {
    std::size_t end = config_toml.find('\n', begin);
    if (end == std::string::npos) end = config_toml.size();
    const std::string line = config_toml.substr(begin, end - begin);
    begin = end + 1;
    if (line.starts_with("[")) break;  // the stage tables follow the top-level keys
    const std::size_t eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    const std::string key = line.substr(0, eq);
    std::string value = line.substr(eq + 3);
    if (key == "normalization") {
      if (value.size() < 2 || value.front() != '"' || value.back() != '"') {
        return Error{"config.toml: normalization must be a quoted name, got " + value};
      }
      Result<std::uint32_t> id = nn::ParseNormalizationName(value.substr(1, value.size() - 2));
      if (!id) return Error{"config.toml: " + id.error().message};
      normalization.id = *id;
    } else if (key == "input_scale_per_m") {
      if (Status s = ParseNumber("input_scale_per_m", value, normalization.scale_per_m); !s.ok()) {
        return Error{"config.toml: " + s.error().message};
      }
    }
  }
  if (Status s = nn::ValidateNormalization(normalization); !s.ok()) {
    return Error{"config.toml: " + s.error().message};
  }
  return normalization;
}

std::string DescribeTrainConfig(const TrainCommand& c) {
  const TrainConfig& t = c.config;
  const RewardConfig& r = t.environment.reward;
  std::string out = fmt::format(
      "ablation = \"{}\"\nseed = {}\nworkers = {}\nepisodes_per_iteration = {}\n"
      "episode_steps = {}\nreward = \"{}\"\nbeta = [{}, {}, {}, {}]\nsigma_unit_m = {}\n"
      "beta_gain = {}\ngain_scale_m = {}\ngain_deadzone_m = {}\ngain_only_when_degenerate = {}\n"
      "action_cost = {}\ncost_only_when_not_degenerate = {}\n"
      "beta_error = {}\nerror_scale_m = {}\nbeta_regret = {}\nregret_scale_m = {}\n"
      "regret_log = {}\n"
      "learning_rate = {}\ngamma = {}\nclip = {}\nepochs = {}\nminibatch = {}\n"
      "gae_lambda = {}\ntarget_kl = {}\nlogit_bound = {}\nadvantage_groups = \"{}\"\n"
      "critic = \"{}\"\nsigma_start = {}\nsigma_end = {}\n"
      "normalization = \"{}\"\ninput_scale_per_m = {}\n",
      c.ablation, t.seed, t.workers, t.episodes_per_iteration, t.environment.episode_steps,
      RewardKindName(r.kind), r.beta_covariance, r.beta_score, r.beta_neff, r.beta_smoothness,
      r.sigma_unit_m, r.beta_gain, r.gain_scale_m, r.gain_deadzone_m, r.gain_only_when_degenerate,
      r.action_cost, r.cost_only_when_not_degenerate, r.beta_error, r.error_scale_m, r.beta_regret,
      r.regret_scale_m, r.regret_log, t.ppo.learning_rate, t.ppo.gamma, t.ppo.clip, t.ppo.epochs,
      t.ppo.minibatch, t.ppo.gae_lambda, t.ppo.target_kl, t.ppo.logit_bound,
      AdvantageGroupsName(t.ppo.advantage_groups),
      !t.ppo.use_critic ? "none" : (t.separate_critic ? "separate" : "shared backbone"),
      t.exploration.sigma_start, t.exploration.sigma_end,
      nn::NormalizationName(t.environment.normalization.id),
      t.environment.normalization.scale_per_m);
  for (std::size_t i = 0; i < t.stages.size(); ++i) {
    const StageConfig& s = t.stages[i];
    out += fmt::format(
        "\n[[stage]]\nname = \"{}\"\nscenes = {}\nepisodes = {}\nfreeze_backbone = {}\n"
        "freeze_neck = {}\n",
        s.name, Join(s.scenarios), s.episodes, s.freeze_backbone, s.freeze_neck);
    if (s.learning_rate > 0.0) out += fmt::format("learning_rate = {}\n", s.learning_rate);
  }
  return out;
}

}  // namespace doa::train
