// `doa-train probe`: can the DOA network tell degenerate updates from the others at all, given
// only its input (the normalised p_u, p_z clouds of two updates)? A diagnostic, not a way to
// train the shipped agent: it fits the network's policy logit to the simulator's ground-truth
// degeneracy labels (binary cross-entropy) on states recorded with constant actions, and reports
// the detection ratio (a > 0.75 vs the label, the evaluation's metric) on held-out episodes of
// the training scenes and on scenes it never saw. If this supervised fit cannot separate the
// scenes, no reward will teach PPO to; if it can, the limit is the reinforcement signal.
// With `init_model` + `freeze_backbone` it asks the same of a trained run's frozen backbone
// (what stage 2 of the transfer learning can still change).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/result.h"
#include "nn/train/environment.h"

namespace doa::train {

struct ProbeOptions {
  std::vector<std::string> train_scenes = {"train-warehouse", "train-corridor-40m",
                                           "train-corridor-bend", "train-corridor-smooth-45m"};
  // Never fitted; run with the scenario's own evaluation filter settings, as the eval table.
  std::vector<std::string> test_scenes = {"eval-corridor-featureless-60m", "eval-office"};
  // The constant a each recorded episode is driven with (the clouds depend on it).
  std::vector<double> actions = {0.1, 0.5, 0.9};
  int episodes = 2;  // per scene and action; in training scenes the odd ones are held out
  EnvironmentOptions environment;  // training-scene settings (scenario set per episode)
  int epochs = 40;
  double learning_rate = 1e-3;
  int minibatch = 200;
  std::uint64_t seed = 1;
  std::string init_model;  // a run's model.pt to start from; empty: torch's initialisation
  bool freeze_backbone = false;
  int workers = 2;
  bool quiet = false;
};

struct ProbeRow {
  std::string scene;
  std::string split;  // "fit", "held-out" (training scene) or "unseen" (test scene)
  double a = 0.0;     // the constant action the states were recorded with
  int states = 0;
  double degenerate_fraction = 0.0;
  double detection_ratio = 0.0;  // (a_net > 0.75) == label
  double balanced_accuracy =
      0.0;  // mean of the per-class ratios at 0.75 (NaN-free: 1 class → its ratio)
  double mean_a_degenerate = -1.0;  // −1: no such state
  double mean_a_other = -1.0;
};

struct ProbeResult {
  std::vector<ProbeRow> rows;
  double first_epoch_loss = 0.0;
  double last_epoch_loss = 0.0;
  int fit_states = 0;
};

Result<ProbeResult> RunSeparabilityProbe(const ProbeOptions& options);
std::string FormatProbe(const ProbeResult& result);

}  // namespace doa::train
