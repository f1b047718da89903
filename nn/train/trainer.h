// The training run: PPO in stages with transfer learning (paper Section VI-B, Fig. 5). Stage 1
// trains the whole network in a feature-rich scene; stage 2 freezes the backbone (pair layer,
// fc1, fc2 of policy and critic, which share it) and fine-tunes neck, attention, policy head
// and critic head in the corridor scenes. The ablation switches of the paper's E1–E6 change
// which stages run and what is frozen or shared. Progress on the terminal, per-episode and
// per-update CSV logs, checkpoints every few iterations and --resume; deterministic for a seed
// whatever the number of workers.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/result.h"
#include "nn/train/action_distribution.h"
#include "nn/train/environment.h"
#include "nn/train/ppo.h"

namespace doa::train {

struct StageConfig {
  std::string name;
  // Scenarios, cycled episode by episode (a name may repeat to weight it).
  std::vector<std::string> scenarios;
  int episodes = 0;
  bool freeze_backbone = false;  // pair + fc1 + fc2
  bool freeze_neck = false;      // neck1 + neck2 (ablation E5 with freeze_backbone)
  // > 0: this stage's Adam learning rate instead of PpoConfig::learning_rate. Why: at the
  // paper's 0.002 a stage-2 batch moved every scene's a together by 0.3–0.5 (KL up to 0.6 per
  // batch even with --target-kl), so where a run stopped decided the agent
  // (docs/experiments/2026-12-22-training-per-label-advantages-log-regret.md).
  double learning_rate = 0.0;
};

struct TrainConfig {
  std::string run_dir;
  std::uint64_t seed = 1;
  int workers = 2;
  int episodes_per_iteration = 4;  // one PPO batch
  EnvironmentOptions environment;  // scenario set per episode
  PpoConfig ppo;
  ExplorationSchedule exploration;
  std::vector<StageConfig> stages;
  bool separate_critic = false;  // ablation E6: the critic has its own backbone
  int checkpoint_every = 5;      // iterations
  bool resume = false;
  // Stop (with a checkpoint) after this many iterations in this process; 0 = run to the end.
  // Lets a long run be done in pieces with --resume.
  int max_iterations = 0;
  bool quiet = false;
  bool plot = true;  // draw reward-curve.png at checkpoints (python3-matplotlib)
};

// The paper's default: stage 1 in train-warehouse, stage 2 in the corridors with the backbone
// frozen. `stage1_episodes` + `stage2_episodes` = the paper's 1000 episodes by default.
std::vector<StageConfig> TransferStages(int stage1_episodes, int stage2_episodes);

// Runs (or resumes) the whole configuration; writes under run_dir:
//   episodes.csv, updates.csv, checkpoint/ (model.pt, optimizer.pt, state.txt),
//   final/model.pt and states.bin (recorded observations for calibration and parity).
Status Train(const TrainConfig& config);

// Task for global episode `index` of `stage` (its i-th episode): seeds, scenario and start
// offset, all derived from the run seed so any episode can be re-run alone.
EpisodeTask MakeEpisodeTask(const TrainConfig& config, const StageConfig& stage, int stage_index,
                            int index_in_stage, int global_index, double route_length_m,
                            double episode_length_m);

// SplitMix64: the seed derivation used for every stream of the run.
std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0);

}  // namespace doa::train
