#include "nn/train/train_options.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "common/comma_list.h"
#include "nn/engine/normalize.h"
#include "slam/operating_point.h"

namespace doa::train {
namespace {

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "\"" : ", \"") + s + "\"";
  return "[" + out + "]";
}

// A number of a run's config.toml (DescribeTrainConfig wrote it with fmt).
Status ParseConfigNumber(const std::string& key, const std::string& text, float& out) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc() || stop != end || !std::isfinite(value)) {
    return Error{fmt::format("{}: not a number: '{}'", key, text)};
  }
  out = static_cast<float>(value);
  return Status::Ok();
}

std::string CommaJoin(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ",") + s;
  return out;
}

}  // namespace

void AddRewardOptions(CLI::App& app, RewardConfig& r, std::string& kind) {
  app.add_option("--reward", kind,
                 "paper: eq. (15) alone; privileged: with the ground-truth gain (default paper)")
      ->type_name("paper|privileged");
  app.add_option("--action-cost", r.action_cost, "privileged: cost per unit of a")
      ->capture_default_str();
  app.add_option("--beta-gain", r.beta_gain, "privileged: weight of the ground-truth gain")
      ->capture_default_str();
  app.add_option("--gain-scale", r.gain_scale_m, "privileged: tanh scale of the error gain, m")
      ->capture_default_str();
  app.add_option("--gain-deadzone", r.gain_deadzone_m,
                 "privileged: error gains below M earn nothing, larger ones are shrunk by M, m")
      ->capture_default_str();
  app.add_flag("--gain-when-degenerate", r.gain_only_when_degenerate,
               "privileged: the gain (and the regret) count only on updates the simulator labels "
               "degenerate (neutral elsewhere; default: every update)");
  app.add_flag("--cost-when-not-degenerate", r.cost_only_when_not_degenerate,
               "privileged: the action cost counts only on updates the simulator labels not "
               "degenerate (default: every update)");
  app.add_option("--beta-error", r.beta_error,
                 "privileged: weight of exp(-e / error-scale), e the cloud's absolute "
                 "ground-truth error (0: off; meant with --gae-lambda)")
      ->capture_default_str();
  app.add_option("--error-scale", r.error_scale_m,
                 "privileged: error at which that term falls to 1/e, m")
      ->capture_default_str();
  app.add_option("--beta-regret", r.beta_regret,
                 "privileged: weight of -tanh(rho / regret-scale), rho the kept cloud's error "
                 "minus the better of p_u's and p_z's (0: off)")
      ->capture_default_str();
  app.add_option("--regret-scale", r.regret_scale_m, "privileged: tanh scale of that regret, m")
      ->capture_default_str();
  app.add_flag("--regret-log", r.regret_log,
               "privileged: the regret is -ln(1 + max(rho, 0) / regret-scale) instead of the "
               "tanh (its pull on a does not fade toward a = 1)");
  app.add_option("--sigma-unit", r.sigma_unit_m,
                 "length unit of sigma_x^2 + sigma_y^2 in eq. (15), m")
      ->capture_default_str();
}

// What the options write before Finish() turns it into a command.
struct TrainFlags::Values {
  TrainCommand command;
  std::string config_path;
  std::string reward_kind;
  std::string advantage_groups;
  std::string normalization;
  int stage1 = 300;
  int stage2 = 700;
  std::string scenes1 = "train-warehouse";
  std::string scenes2 = CommaJoin(TransferStages(0, 0)[1].scenarios);
  double stage2_lr = 0.0;
  std::string recipe;  // expanded before parsing (ExpandRecipes): listed here for --help
  CLI::Option* config = nullptr;
  CLI::Option* input_scale = nullptr;
};

TrainFlags::TrainFlags(CLI::App& app) : values_(std::make_unique<Values>()) {
  Values& v = *values_;
  TrainConfig& t = v.command.config;
  app.add_option("--recipe", v.recipe,
                 "every option below as `key = value` lines of a TOML file (the key "
                 "is the flag without \"--\": seed = 1, regret-log = true, "
                 "stage1-scenes = [\"a\", \"b\"]); flags on the command line "
                 "override it. make train uses nn/train/shipped-recipe.toml")
      ->type_name("FILE");
  v.config = app.add_option("--config", v.config_path,
                            "the filter's operating point: the [slam] tables of this file "
                            "(default: config/doa-slamd.toml, what the robot runs)")
                 ->type_name("FILE");
  app.add_option("--run-dir", t.run_dir,
                 "episodes.csv, updates.csv, reward-curve.png, checkpoint/, final/, config.toml "
                 "(the options), operating-point.toml (the [slam] tables)")
      ->required()
      ->type_name("DIR");
  app.add_flag("--resume", t.resume, "continue from DIR/checkpoint (same options)");
  app.add_option("--export", v.command.export_dir,
                 "export the final policy to DIR (.doaw + parity check)")
      ->type_name("DIR");
  app.add_option("--seed", t.seed, "run seed")->capture_default_str();
  app.add_option("--workers", t.workers, "parallel environments")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--ablation", v.command.ablation,
                 "E1 policy+critic+transfer, E2 no transfer, E3 no critic, E4 no critic and no "
                 "transfer, E5 transfer with backbone and neck frozen, E6 separate critic")
      ->capture_default_str();
  app.add_option("--stage1-episodes", v.stage1, "feature-rich stage")->capture_default_str();
  app.add_option("--stage2-episodes", v.stage2, "corridor stage (the paper: 1000 in all)")
      ->capture_default_str();
  app.add_option("--stage1-scenes", v.scenes1, "comma-separated scenes of stage 1")
      ->capture_default_str();
  app.add_option("--stage2-lr", v.stage2_lr, "Adam learning rate of stage 2 (default: --lr's)");
  app.add_option("--stage2-scenes", v.scenes2, "comma-separated scenes of stage 2 (cycled)")
      ->capture_default_str();
  app.add_option("--episodes-per-iteration", t.episodes_per_iteration, "episodes per PPO batch")
      ->capture_default_str();
  app.add_option("--steps", t.environment.episode_steps, "time steps per episode")
      ->capture_default_str();
  AddRewardOptions(app, t.environment.reward, v.reward_kind);
  app.add_option("--lr", t.ppo.learning_rate, "PPO: Adam learning rate")->capture_default_str();
  app.add_option("--gamma", t.ppo.gamma, "PPO: discount")->capture_default_str();
  app.add_option("--clip", t.ppo.clip, "PPO: ratio clip")->capture_default_str();
  app.add_option("--epochs", t.ppo.epochs, "PPO: epochs per batch")->capture_default_str();
  app.add_option("--minibatch", t.ppo.minibatch, "PPO: minibatch size")->capture_default_str();
  app.add_option("--gae-lambda", t.ppo.gae_lambda, "PPO: GAE lambda (0: one-step TD)")
      ->capture_default_str();
  app.add_option("--target-kl", t.ppo.target_kl,
                 "stop a batch's epochs once a minibatch's approximate KL passes 1.5 X (0: off, "
                 "every epoch runs)")
      ->capture_default_str();
  app.add_option("--logit-bound", t.ppo.logit_bound,
                 "soft wall: the loss gains mean(relu(|mu| - X)^2) on the policy's mean logit "
                 "(0: off; 4.6 is a in [0.01, 0.99])")
      ->capture_default_str();
  app.add_option("--advantage-groups", v.advantage_groups,
                 "advantages normalised over the whole batch (default), per scenario, or per "
                 "simulator label (degenerate or not)")
      ->type_name("batch|scene|label");
  app.add_option("--sigma-start", t.exploration.sigma_start,
                 "exploration sigma on the logit at the start of a stage")
      ->capture_default_str();
  app.add_option("--sigma-end", t.exploration.sigma_end,
                 "exploration sigma on the logit at the end of a stage")
      ->capture_default_str();
  app.add_option("--normalization", v.normalization,
                 "network input normalisation (nn/engine/normalize.h; default fixed-scale)")
      ->type_name("fixed-scale|cloud-scale|minor-axis-scale");
  v.input_scale = app.add_option("--input-scale", t.environment.normalization.scale_per_m,
                                 "network input per metre: the scale (fixed-scale, default 10) "
                                 "or the largest scale (cloud-scale, minor-axis-scale: default "
                                 "1000)");
  app.add_option("--checkpoint-every", t.checkpoint_every, "iterations between checkpoints")
      ->capture_default_str();
  app.add_option("--max-iterations", t.max_iterations,
                 "stop with a checkpoint after N iterations (resume later; 0: no limit)")
      ->capture_default_str();
  app.add_flag("--quiet", t.quiet, "no progress lines");
}

TrainFlags::~TrainFlags() = default;

Result<TrainCommand> TrainFlags::Finish() const {
  const Values& v = *values_;
  TrainCommand c = v.command;
  TrainConfig& t = c.config;
  if (v.config->count() > 0) {
    Result<slam::FilterConfig> filter = slam::LoadOperatingPoint(v.config_path);
    if (!filter) return Error{"--config: " + filter.error().message};
    t.environment.filter = *filter;
    c.operating_point_path = v.config_path;
  }
  if (!v.reward_kind.empty()) {
    Result<RewardKind> kind = ParseRewardKind(v.reward_kind);
    if (!kind) return Error{"--reward: " + kind.error().message};
    t.environment.reward.kind = *kind;
  }
  if (!v.advantage_groups.empty() &&
      !ParseAdvantageGroups(v.advantage_groups, t.ppo.advantage_groups)) {
    return Error{fmt::format("--advantage-groups: expected batch, scene or label, got '{}'",
                             v.advantage_groups)};
  }
  if (!v.normalization.empty()) {
    Result<std::uint32_t> id = nn::ParseNormalizationName(v.normalization);
    if (!id) return Error{"--normalization: " + id.error().message};
    t.environment.normalization.id = *id;
  }
  if (v.input_scale->count() == 0 &&
      (t.environment.normalization.id == nn::kCloudScaleNormalization ||
       t.environment.normalization.id == nn::kMinorAxisScaleNormalization)) {
    t.environment.normalization.scale_per_m = nn::kDefaultCloudScaleMaxPerM;
  }
  if (Status s = nn::ValidateNormalization(t.environment.normalization); !s.ok()) {
    return Error{"--normalization/--input-scale: " + s.error().message};
  }
  const int stage1 = v.stage1;
  const int stage2 = v.stage2;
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
  stages[0].scenarios = SplitCommaList(v.scenes1);
  stages[1].scenarios = SplitCommaList(v.scenes2);
  if (!(v.stage2_lr >= 0.0)) return Error{"--stage2-lr must be > 0 (or 0: --lr's)"};
  stages[1].learning_rate = v.stage2_lr;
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

Result<TrainCommand> ParseTrainCommand(const std::vector<std::string>& args) {
  Result<std::vector<std::string>> expanded = ExpandRecipes(args);
  if (!expanded) return expanded.error();
  CLI::App app{"", "doa-train train"};
  const TrainFlags flags(app);
  if (std::optional<std::string> error = cli::TryParse(app, *expanded)) return Error{*error};
  return flags.Finish();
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
      if (Status s = ParseConfigNumber("input_scale_per_m", value, normalization.scale_per_m);
          !s.ok()) {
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
