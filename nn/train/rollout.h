// Episodes in parallel: a fixed pool of worker threads, each with its own environments and its
// own copy of the policy (libtorch, one intra-op thread). Task i always runs on worker
// i mod workers with its own noise stream seeded from the task, and results come back in task
// order, so a run is bit-identical whatever the scheduling and however many workers there are.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/result.h"
#include "nn/engine/calibrate.h"
#include "nn/engine/network_weights.h"
#include "nn/train/environment.h"

namespace doa::train {

struct Transition {
  nn::TokenPair observation;
  float u = 0.0F;   // the sampled pre-sigmoid action (the mean when deterministic)
  float mu = 0.0F;  // the policy's mean logit when sampling
  float reward = 0.0F;
  bool degenerate = false;
  float applied_a = 0.0F;
};

struct EpisodeTask {
  int index = 0;  // global episode number (also seeds the exploration noise)
  std::string scenario;
  EpisodeSpec spec;
  double sigma = 1.0;  // exploration σ on the logit; ignored when deterministic
  bool deterministic = false;
  std::uint64_t noise_seed = 0;
};

struct EpisodeRecord {
  EpisodeTask task;
  std::vector<Transition> transitions;
  // The state after the last transition when the step limit truncated the episode.
  bool has_final_observation = false;
  nn::TokenPair final_observation;
  // Per-episode sums for the logs.
  RewardTerms reward_sum;
  double final_error_m = 0.0;  // mean error of the chosen cloud after the last update
  double wall_s = 0.0;

  double Return() const { return reward_sum.total; }
  double MeanA() const;
  double DetectionRatio(double threshold = 0.75) const;  // (a > threshold) == label
  double DegenerateFraction() const;
};

class RolloutPool {
 public:
  // `base` gives everything but the scenario, which each task names.
  RolloutPool(int workers, const EnvironmentOptions& base);
  ~RolloutPool();
  RolloutPool(const RolloutPool&) = delete;
  RolloutPool& operator=(const RolloutPool&) = delete;

  Result<std::vector<EpisodeRecord>> Run(const nn::NetworkWeights& policy,
                                         std::span<const EpisodeTask> tasks);
  int workers() const;

 private:
  struct Worker;
  EnvironmentOptions base_;
  std::vector<std::unique_ptr<Worker>> workers_;
};

}  // namespace doa::train
