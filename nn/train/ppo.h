// PPO (Schulman et al. 2017; the paper's eq. (L)) on the DOA network: the clipped surrogate on
// the Gaussian-on-logit policy (nn/train/action_distribution.h), the critic's squared TD error,
// Adam. Advantage: the one-step TD error r + γV(s') − V(s) as in the paper's supplement, or
// GAE(λ) when gae_lambda > 0; without a critic (the paper's ablations E3/E4) the normalised
// discounted return. Single-threaded torch, deterministic minibatch order from a seed.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "nn/torch_model/doa_torch_model.h"
#include "nn/train/rollout.h"

namespace doa::train {

using nn::DoaNet;
using nn::DoaNetOutput;

// Which transitions share one advantage mean and standard deviation before the surrogate.
enum class AdvantageGroups {
  kBatch,  // the whole batch (the usual PPO; the shipped weights)
  kScene,  // the transitions of one scenario
  kLabel,  // the transitions the simulator labels degenerate, and the rest (simulation only)
};

std::string AdvantageGroupsName(AdvantageGroups groups);
// "batch", "scene" or "label"; false for anything else.
bool ParseAdvantageGroups(const std::string& name, AdvantageGroups& out);

struct PpoConfig {
  double learning_rate = 0.002;  // paper Table II
  double gamma = 0.98;           // paper Table II
  double clip = 0.2;             // paper Table II
  int epochs = 5;                // paper Table II: T_epochs
  int minibatch = 200;
  double value_coefficient = 0.5;
  double max_grad_norm = 0.5;
  double gae_lambda = 0.0;  // 0: one-step TD advantage
  // > 0: a batch's remaining minibatches (all epochs) are skipped once a minibatch's approximate
  // KL to the batch's old policy exceeds 1.5·target_kl, before its step (the usual PPO
  // safeguard). 0: off, every epoch runs (the paper's setting, the shipped weights). Why: with a
  // fixed learning rate the same logit step is a larger policy change the smaller the
  // exploration σ; late in a stage the median KL per batch reached 0.1–0.5
  // (docs/experiments/2026-12-21-training-what-limits-the-corridor-a.md).
  double target_kl = 0.0;
  // > 0: the loss gains mean(relu(|μ| − logit_bound)²), a soft wall on the policy's mean logit
  // (|μ| ≤ 4.6 is a ∈ [0.01, 0.99]). 0: off (the shipped weights). Why: Adam's steps do not
  // shrink with the gradient, so once a scene's a is near 0 the logit keeps walking away
  // (μ ≈ −7 within 50 episodes in the RGG run of
  // docs/experiments/2026-12-22-training-probe-and-regret-reward.md), where the sigmoid's
  // slope a(1 − a) and σ's exploration no longer reach any a that earns more; a scene that shares
  // those features (the frozen backbone) is then stuck at a ≈ 0
  // (docs/experiments/2026-12-22-training-probe-and-regret-reward.md).
  double logit_bound = 0.0;
  // kScene / kLabel: every group's advantages get mean 0 and standard deviation 1 on their own.
  // Why: with one normalisation per batch the corridors' regret advantages (O(1) on labelled
  // updates) dwarf a feature-rich scene's action-cost advantages (O(0.1)), so the shared
  // features follow the corridors to a ≈ 1 everywhere
  // (docs/experiments/2026-12-22-training-probe-and-regret-reward.md, RGG-MIX); per group each kind
  // of update pulls with the same weight. The labels only weight the loss; the policy's input stays
  // the particle clouds.
  AdvantageGroups advantage_groups = AdvantageGroups::kBatch;
  bool use_critic = true;
  // The critic head predicts V·(1 − γ): returns of ~1/(1 − γ) rewards stay O(1) for the head.
  bool scale_values = true;
};

struct PpoStats {
  double policy_loss = 0.0;
  double value_loss = 0.0;
  double approx_kl = 0.0;  // mean over the minibatches examined, the one that stopped a batch too
  double clip_fraction = 0.0;
  double mean_advantage = 0.0;  // before normalisation
  double explained_variance = 0.0;
  int transitions = 0;
  int minibatches = 0;  // optimiser steps taken (fewer than epochs × batches after a KL stop)
};

class PpoLearner {
 public:
  // `critic` is null when the policy's own critic head (shared backbone) is used; otherwise a
  // separate network whose critic head is trained (ablation E6). `parameters` are those the
  // optimiser updates (frozen groups left out).
  PpoLearner(DoaNet policy, DoaNet critic, const PpoConfig& config,
             std::vector<torch::Tensor> parameters);

  PpoStats Update(const std::vector<EpisodeRecord>& episodes, double sigma,
                  std::uint64_t shuffle_seed);

  torch::optim::Adam& optimizer() { return *optimizer_; }
  const PpoConfig& config() const { return config_; }

 private:
  torch::Tensor Values(const torch::Tensor& tokens, const DoaNetOutput& policy_out);

  DoaNet policy_;
  DoaNet critic_;
  PpoConfig config_;
  std::vector<torch::Tensor> parameters_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
};

// (advantage − mean) / standard deviation, the mean and deviation taken over the entries with
// the same `group` id (ids are any non-negative integers; one group is the usual batch
// normalisation). A group whose advantages are all equal maps to 0.
std::vector<float> NormalizeAdvantagesPerGroup(std::span<const double> advantage,
                                               std::span<const int> group);

// [n, 2, 120] float tensor of observations (token 0 previous, token 1 current).
torch::Tensor StackObservations(const std::vector<const nn::TokenPair*>& observations);

}  // namespace doa::train
