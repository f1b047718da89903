#include "nn/train/trainer.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "common/atomic_file.h"
#include "common/monotonic_clock.h"
#include "common/source_paths.h"
#include "nn/torch_model/doa_torch_model.h"
#include "nn/train/recorded_states.h"
#include "nn/train/rollout.h"

namespace doa::train {

using nn::DoaNet;

std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = seed ^ (a * 0x9E3779B97F4A7C15ULL) ^ (b * 0xC2B2AE3D27D4EB4FULL);
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::vector<StageConfig> TransferStages(int stage1_episodes, int stage2_episodes) {
  StageConfig one;
  one.name = "feature-rich";
  one.scenarios = {"train-warehouse"};
  one.episodes = stage1_episodes;
  StageConfig two;
  two.name = "corridors";
  // Mostly corridors; one warehouse episode in four keeps the feature-rich behaviour (a ≈ 0)
  // from being forgotten while the head is fine-tuned.
  two.scenarios = {"train-corridor-40m", "train-corridor-bend", "train-corridor-40m",
                   "train-warehouse"};
  two.episodes = stage2_episodes;
  two.freeze_backbone = true;
  return {one, two};
}

EpisodeTask MakeEpisodeTask(const TrainConfig& config, const StageConfig& stage, int stage_index,
                            int index_in_stage, int global_index, double route_length_m,
                            double episode_length_m) {
  EpisodeTask task;
  task.index = global_index;
  task.scenario =
      stage.scenarios[static_cast<std::size_t>(index_in_stage) % stage.scenarios.size()];
  const auto g = static_cast<std::uint64_t>(global_index);
  const auto s = static_cast<std::uint64_t>(stage_index);
  task.spec.sim_seed = MixSeed(config.seed, g, 1) & 0xFFFFFFFFULL;
  task.spec.filter_seed = MixSeed(config.seed, g, 2);
  task.noise_seed = MixSeed(config.seed, g, 3);
  std::mt19937_64 start(MixSeed(config.seed, g, 4 + s));
  const double usable = std::max(0.0, route_length_m - episode_length_m);
  task.spec.start_m = std::uniform_real_distribution<double>(0.0, 1.0)(start) * usable;
  return task;
}

namespace {

struct RunState {
  int stage = 0;
  int episode_in_stage = 0;
  int global_episode = 0;
  int iteration = 0;
  double wall_s = 0.0;  // training wall time before this process
};

std::string StateText(const RunState& s) {
  return fmt::format(
      "stage={}\nepisode_in_stage={}\nglobal_episode={}\niteration={}\nwall_s={:.1f}\n", s.stage,
      s.episode_in_stage, s.global_episode, s.iteration, s.wall_s);
}

Result<RunState> ReadState(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot open checkpoint state"};
  RunState s;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos)
      return Error{fmt::format("{}:{}: expected key=value", path, line_no)};
    const std::string key = line.substr(0, eq);
    const std::string value = line.substr(eq + 1);
    try {
      if (key == "stage")
        s.stage = std::stoi(value);
      else if (key == "episode_in_stage")
        s.episode_in_stage = std::stoi(value);
      else if (key == "global_episode")
        s.global_episode = std::stoi(value);
      else if (key == "iteration")
        s.iteration = std::stoi(value);
      else if (key == "wall_s")
        s.wall_s = std::stod(value);
      else
        return Error{fmt::format("{}:{}: unknown key '{}'", path, line_no, key)};
    } catch (const std::exception&) {
      return Error{fmt::format("{}:{}: bad value for {}", path, line_no, key)};
    }
  }
  return s;
}

// Keeps the header and the rows whose first column (the episode or iteration) is below
// `limit`: what a resumed run must continue from.
Status TruncateCsv(const std::string& path, int limit) {
  std::ifstream in(path);
  if (!in) return Status::Ok();
  std::string out;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (header || std::stoi(line.substr(0, line.find(','))) < limit) out += line + "\n";
    header = false;
  }
  in.close();
  return WriteFileAtomically(path, out);
}

// Copies the checkpoint directory (model, optimiser, state) to `snapshot`, replacing it; written
// beside and renamed, so an interrupted copy never leaves a half snapshot under that name.
Status SnapshotCheckpoint(const std::string& checkpoint, const std::string& snapshot) {
  std::error_code ec;
  const std::string partial = snapshot + ".partial";
  std::filesystem::remove_all(partial, ec);
  std::filesystem::copy(checkpoint, partial, std::filesystem::copy_options::recursive, ec);
  if (ec) return Error{fmt::format("{}: cannot copy the checkpoint: {}", partial, ec.message())};
  std::filesystem::remove_all(snapshot, ec);
  std::filesystem::rename(partial, snapshot, ec);
  if (ec) return Error{fmt::format("{}: cannot write: {}", snapshot, ec.message())};
  return Status::Ok();
}

void AppendLine(const std::string& path, const std::string& header, const std::string& line) {
  const bool fresh = !std::filesystem::exists(path);
  std::ofstream out(path, std::ios::app);
  if (fresh) out << header << '\n';
  out << line << '\n';
}

constexpr const char* kEpisodeHeader =
    "episode,stage,scenario,start_m,sim_seed,steps,return,mean_reward,covariance,score,neff,"
    "smoothness,gain,action,error_gain_mm,final_error_m,mean_a,degenerate_fraction,"
    "detection_ratio,sigma,wall_s,error_term,regret_term,regret_mm";
constexpr const char* kUpdateHeader =
    "iteration,stage,episodes_done,transitions,policy_loss,value_loss,approx_kl,clip_fraction,"
    "explained_variance,mean_advantage,sigma,wall_s,minibatches";

std::string EpisodeLine(const EpisodeRecord& r, int stage) {
  const double steps = std::max<double>(1.0, static_cast<double>(r.transitions.size()));
  const RewardTerms& s = r.reward_sum;
  return fmt::format(
      "{},{},{},{:.3f},{},{},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.4f},"
      "{:.4f},{:.4f},{:.3f},{:.4f},{:.4f},{:.2f},{:.5f},{:.5f},{:.4f}",
      r.task.index, stage, r.task.scenario, r.task.spec.start_m, r.task.spec.sim_seed,
      r.transitions.size(), s.total, s.total / steps, s.covariance / steps, s.score / steps,
      s.neff / steps, s.smoothness / steps, s.gain / steps, s.action / steps,
      1e3 * s.error_gain_m / steps, r.final_error_m, r.MeanA(), r.DegenerateFraction(),
      r.DetectionRatio(), r.task.sigma, r.wall_s, s.error / steps, s.regret / steps,
      1e3 * s.regret_m / steps);
}

std::string FormatDuration(double s) {
  const int total = static_cast<int>(s + 0.5);
  return total >= 3600 ? fmt::format("{}h{:02d}m", total / 3600, (total % 3600) / 60)
                       : fmt::format("{}m{:02d}s", total / 60, total % 60);
}

void SetTrainable(const std::vector<torch::Tensor>& params, bool trainable) {
  for (torch::Tensor p : params) p.set_requires_grad(trainable);
}

std::vector<torch::Tensor> Trainable(DoaNet& net) {
  std::vector<torch::Tensor> out;
  for (const torch::Tensor& p : net->parameters()) {
    if (p.requires_grad()) out.push_back(p);
  }
  return out;
}

void ConfigureFreezing(DoaNet& net, const StageConfig& stage) {
  SetTrainable(net->parameters(), true);
  if (stage.freeze_backbone) SetTrainable(net->BackboneParameters(), false);
  if (stage.freeze_neck) SetTrainable(net->NeckParameters(), false);
}

void PlotCurves(const std::string& run_dir) {
  const std::string script = std::string(doa::SourceDirectory()) + "/nn/train/plot_training.py";
  const std::string command =
      fmt::format("/usr/bin/python3 '{}' '{}' > /dev/null 2>&1", script, run_dir);
  if (std::system(command.c_str()) != 0) {
    std::fprintf(stderr, "doa-train: warning: could not draw the reward curve (%s)\n",
                 command.c_str());
  }
}

}  // namespace

Status Train(const TrainConfig& config) {
  if (config.stages.empty()) return Error{"training needs at least one stage"};
  for (const StageConfig& s : config.stages) {
    if (s.scenarios.empty() || s.episodes < 0) {
      return Error{fmt::format("stage '{}' needs scenarios and episodes >= 0", s.name)};
    }
  }
  if (config.episodes_per_iteration < 1) return Error{"episodes_per_iteration must be >= 1"};
  std::error_code ec;
  std::filesystem::create_directories(config.run_dir + "/checkpoint", ec);
  if (ec) return Error{fmt::format("{}: cannot create: {}", config.run_dir, ec.message())};
  const std::string episodes_csv = config.run_dir + "/episodes.csv";
  const std::string updates_csv = config.run_dir + "/updates.csv";
  const std::string checkpoint = config.run_dir + "/checkpoint";

  torch::set_num_threads(1);
  torch::manual_seed(config.seed);
  DoaNet policy;
  DoaNet critic(nullptr);
  if (config.separate_critic) critic = DoaNet();

  RunState state;
  if (config.resume && std::filesystem::exists(checkpoint + "/state.txt")) {
    Result<RunState> loaded = ReadState(checkpoint + "/state.txt");
    if (!loaded) return loaded.error();
    state = *loaded;
    torch::load(policy, checkpoint + "/model.pt");
    if (!critic.is_empty()) torch::load(critic, checkpoint + "/critic.pt");
    if (Status s = TruncateCsv(episodes_csv, state.global_episode); !s.ok()) return s;
    if (Status s = TruncateCsv(updates_csv, state.iteration); !s.ok()) return s;
    std::fprintf(stderr, "doa-train: resuming at stage %d, episode %d (iteration %d)\n",
                 state.stage + 1, state.global_episode, state.iteration);
  } else {
    std::filesystem::remove(episodes_csv, ec);
    std::filesystem::remove(updates_csv, ec);
  }

  int total_episodes = 0;
  for (const StageConfig& s : config.stages) total_episodes += s.episodes;
  RolloutPool pool(config.workers, config.environment);
  std::map<std::string, std::pair<double, double>> route_lengths;  // scenario → (route, episode)
  auto lengths_of = [&](const std::string& scenario) -> Result<std::pair<double, double>> {
    auto it = route_lengths.find(scenario);
    if (it != route_lengths.end()) return it->second;
    EnvironmentOptions options = config.environment;
    options.scenario = scenario;
    Result<std::unique_ptr<Environment>> env = Environment::Create(options);
    if (!env) return env.error();
    const std::pair<double, double> l{(*env)->route_length_m(), (*env)->EpisodeLength_m()};
    route_lengths.emplace(scenario, l);
    return l;
  };

  const std::int64_t start_ns = MonotonicNowNs();
  int episodes_this_process = 0;
  int iterations_this_process = 0;
  std::vector<double> recent_returns;
  const bool resumed_mid_stage = config.resume && state.episode_in_stage > 0;
  for (; state.stage < static_cast<int>(config.stages.size()); ++state.stage) {
    const StageConfig& stage = config.stages[static_cast<std::size_t>(state.stage)];
    ConfigureFreezing(policy, stage);
    if (!critic.is_empty()) ConfigureFreezing(critic, stage);
    std::vector<torch::Tensor> params = Trainable(policy);
    if (!critic.is_empty()) {
      for (const torch::Tensor& p : Trainable(critic)) params.push_back(p);
    }
    PpoConfig stage_ppo = config.ppo;
    if (stage.learning_rate > 0.0) stage_ppo.learning_rate = stage.learning_rate;
    PpoLearner learner(policy, critic, stage_ppo, params);
    if (resumed_mid_stage && std::filesystem::exists(checkpoint + "/optimizer.pt") &&
        state.episode_in_stage > 0) {
      torch::load(learner.optimizer(), checkpoint + "/optimizer.pt");
    }
    while (state.episode_in_stage < stage.episodes) {
      const int count =
          std::min(config.episodes_per_iteration, stage.episodes - state.episode_in_stage);
      const double progress = static_cast<double>(state.episode_in_stage) / stage.episodes;
      const double sigma = config.exploration.SigmaAt(progress);
      std::vector<EpisodeTask> tasks;
      for (int k = 0; k < count; ++k) {
        const int in_stage = state.episode_in_stage + k;
        const std::string& scenario =
            stage.scenarios[static_cast<std::size_t>(in_stage) % stage.scenarios.size()];
        Result<std::pair<double, double>> lengths = lengths_of(scenario);
        if (!lengths) return lengths.error();
        EpisodeTask task =
            MakeEpisodeTask(config, stage, state.stage, in_stage, state.global_episode + k,
                            lengths->first, lengths->second);
        task.sigma = sigma;
        tasks.push_back(task);
      }
      const nn::NetworkWeights weights = nn::ToNetworkWeights(*policy);
      Result<std::vector<EpisodeRecord>> records = pool.Run(weights, tasks);
      if (!records) return records.error();
      const PpoStats stats = learner.Update(
          *records, sigma, MixSeed(config.seed, static_cast<std::uint64_t>(state.iteration), 77));

      const double wall_s = state.wall_s + static_cast<double>(MonotonicNowNs() - start_ns) * 1e-9;
      double mean_a = 0.0, detection = 0.0, batch_return = 0.0;
      for (const EpisodeRecord& r : *records) {
        AppendLine(episodes_csv, kEpisodeHeader, EpisodeLine(r, state.stage + 1));
        mean_a += r.MeanA() / count;
        detection += r.DetectionRatio() / count;
        batch_return += r.Return() / count;
        recent_returns.push_back(r.Return());
      }
      AppendLine(
          updates_csv, kUpdateHeader,
          fmt::format("{},{},{},{},{:.6f},{:.6f},{:.6f},{:.4f},{:.4f},{:.5f},{:.4f},{:.1f},{}",
                      state.iteration, state.stage + 1, state.global_episode + count,
                      stats.transitions, stats.policy_loss, stats.value_loss, stats.approx_kl,
                      stats.clip_fraction, stats.explained_variance, stats.mean_advantage, sigma,
                      wall_s, stats.minibatches));
      state.episode_in_stage += count;
      state.global_episode += count;
      episodes_this_process += count;
      ++state.iteration;

      const double elapsed = static_cast<double>(MonotonicNowNs() - start_ns) * 1e-9;
      const double eta = elapsed / episodes_this_process * (total_episodes - state.global_episode);
      if (!config.quiet) {
        const std::size_t window = std::min<std::size_t>(20, recent_returns.size());
        double avg = 0.0;
        for (std::size_t i = recent_returns.size() - window; i < recent_returns.size(); ++i) {
          avg += recent_returns[i] / static_cast<double>(window);
        }
        std::fprintf(stderr,
                     "stage %d/%zu %-12s episode %4d/%d  return %7.2f (avg20 %7.2f)  mean a %.3f  "
                     "detect %.2f  sigma %.2f  kl %.4f  ev %.2f  ETA %s\n",
                     state.stage + 1, config.stages.size(), stage.name.c_str(),
                     state.global_episode, total_episodes, batch_return, avg, mean_a, detection,
                     sigma, stats.approx_kl, stats.explained_variance, FormatDuration(eta).c_str());
      }
      const bool stage_done = state.episode_in_stage >= stage.episodes;
      const bool stop =
          config.max_iterations > 0 && ++iterations_this_process >= config.max_iterations;
      if (state.iteration % config.checkpoint_every == 0 || stage_done || stop) {
        RunState saved = state;
        saved.wall_s = wall_s;
        if (stage_done) {
          saved.stage += 1;
          saved.episode_in_stage = 0;
        }
        torch::save(policy, checkpoint + "/model.pt");
        if (!critic.is_empty()) torch::save(critic, checkpoint + "/critic.pt");
        torch::save(learner.optimizer(), checkpoint + "/optimizer.pt");
        if (Status s = WriteFileAtomically(checkpoint + "/state.txt", StateText(saved)); !s.ok()) {
          return s;
        }
        if (stage_done) {
          // Kept at every stage's end, so a later stage can be rerun with other options
          // without the stages before it (nn/train/README.md, "Branching a run").
          if (Status s = SnapshotCheckpoint(checkpoint, config.run_dir + "/checkpoint-stage" +
                                                            std::to_string(state.stage + 1));
              !s.ok()) {
            return s;
          }
        }
        if (config.plot) PlotCurves(config.run_dir);
      }
      if (stop) return Status::Ok();
    }
    state.episode_in_stage = 0;
  }

  // The final policy, and the states it visits in every training scene (deterministic, the
  // mean action): the calibration and parity set of the export.
  std::filesystem::create_directories(config.run_dir + "/final", ec);
  torch::save(policy, config.run_dir + "/final/model.pt");
  std::vector<std::string> scenes;
  for (const StageConfig& s : config.stages) {
    for (const std::string& name : s.scenarios) {
      if (std::find(scenes.begin(), scenes.end(), name) == scenes.end()) scenes.push_back(name);
    }
  }
  std::vector<EpisodeTask> tasks;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    Result<std::pair<double, double>> lengths = lengths_of(scenes[i]);
    if (!lengths) return lengths.error();
    StageConfig single;
    single.scenarios = {scenes[i]};
    EpisodeTask task = MakeEpisodeTask(config, single, 99, 0, 1'000'000 + static_cast<int>(i),
                                       lengths->first, lengths->second);
    task.deterministic = true;
    tasks.push_back(task);
  }
  Result<std::vector<EpisodeRecord>> records = pool.Run(nn::ToNetworkWeights(*policy), tasks);
  if (!records) return records.error();
  std::vector<RecordedState> states;
  for (const EpisodeRecord& r : *records) {
    for (const Transition& t : r.transitions) states.push_back({t.observation, t.degenerate});
  }
  if (Status s = WriteRecordedStates(config.run_dir + "/final/states.bin", states); !s.ok()) {
    return s;
  }
  if (config.plot) PlotCurves(config.run_dir);
  return Status::Ok();
}

}  // namespace doa::train
