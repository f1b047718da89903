#include "nn/train/separability_probe.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <map>
#include <mutex>
#include <numeric>
#include <random>
#include <thread>

#include "nn/torch_model/doa_torch_model.h"
#include "nn/train/ppo.h"
#include "nn/train/trainer.h"

namespace doa::train {
namespace {

// One recorded episode: a scene driven with a constant action.
struct ProbeJob {
  std::string scene;
  bool test_scene = false;
  double a = 0.0;
  int episode = 0;
  std::uint64_t scene_index = 0;
};

struct ProbeEpisode {
  ProbeJob job;
  std::vector<nn::TokenPair> observations;
  std::vector<std::uint8_t> labels;
};

std::string SplitName(const ProbeJob& job) {
  if (job.test_scene) return "unseen";
  return job.episode % 2 == 1 ? "held-out" : "fit";
}

Result<ProbeEpisode> RecordEpisode(const ProbeOptions& options, const ProbeJob& job) {
  EnvironmentOptions env_options = options.environment;
  env_options.scenario = job.scene;
  Result<std::unique_ptr<Environment>> env_or = Environment::Create(env_options);
  if (!env_or) return Error{job.scene + ": " + env_or.error().message};
  Environment& env = **env_or;
  const double usable_m = env.route_length_m() - env.EpisodeLength_m();
  // Episodes at evenly spaced route offsets; the same seeds for every action, so the rows of one
  // scene differ only by a.
  EpisodeSpec spec;
  spec.sim_seed = MixSeed(options.seed, job.scene_index, static_cast<std::uint64_t>(job.episode));
  spec.filter_seed =
      MixSeed(options.seed + 1, job.scene_index, static_cast<std::uint64_t>(job.episode));
  spec.start_m = usable_m > 0.0 ? usable_m * (job.episode + 0.5) / options.episodes : 0.0;
  if (Status s = env.Reset(spec); !s.ok()) return Error{job.scene + ": " + s.error().message};
  ProbeEpisode out;
  out.job = job;
  StepResult step;
  do {
    out.observations.push_back(env.Observation());
    step = env.Step(job.a);
    out.labels.push_back(step.degenerate ? 1 : 0);
  } while (!step.done);
  return out;
}

Result<std::vector<ProbeEpisode>> RecordAll(const ProbeOptions& options) {
  std::vector<ProbeJob> jobs;
  std::uint64_t scene_index = 0;
  for (const auto* scenes : {&options.train_scenes, &options.test_scenes}) {
    for (const std::string& scene : *scenes) {
      for (const double a : options.actions) {
        for (int e = 0; e < options.episodes; ++e) {
          jobs.push_back({scene, scenes == &options.test_scenes, a, e, scene_index});
        }
      }
      ++scene_index;
    }
  }
  std::vector<Result<ProbeEpisode>> results(jobs.size(), Error{"not run"});
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex print_mutex;
  auto work = [&] {
    for (std::size_t i = next++; i < jobs.size(); i = next++) {
      results[i] = RecordEpisode(options, jobs[i]);
      const int n = ++done;
      if (!options.quiet) {
        std::lock_guard<std::mutex> lock(print_mutex);
        std::fprintf(stderr, "probe: recorded %d/%zu episodes (%s, a %.2f)\n", n, jobs.size(),
                     jobs[i].scene.c_str(), jobs[i].a);
      }
    }
  };
  std::vector<std::thread> threads;
  for (int w = 0; w < std::max(1, options.workers); ++w) threads.emplace_back(work);
  for (std::thread& t : threads) t.join();
  std::vector<ProbeEpisode> episodes;
  for (Result<ProbeEpisode>& r : results) {
    if (!r) return r.error();
    episodes.push_back(std::move(*r));
  }
  return episodes;
}

ProbeRow Score(const std::string& scene, const std::string& split, double a,
               const std::vector<float>& predicted, const std::vector<std::uint8_t>& labels) {
  ProbeRow row{scene, split, a};
  row.states = static_cast<int>(labels.size());
  int degenerate = 0, correct = 0, correct_degenerate = 0, correct_other = 0;
  double sum_degenerate = 0.0, sum_other = 0.0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const bool fired = predicted[i] > 0.75F;
    const bool label = labels[i] != 0;
    correct += fired == label ? 1 : 0;
    if (label) {
      ++degenerate;
      correct_degenerate += fired ? 1 : 0;
      sum_degenerate += static_cast<double>(predicted[i]);
    } else {
      correct_other += fired ? 0 : 1;
      sum_other += static_cast<double>(predicted[i]);
    }
  }
  const int other = row.states - degenerate;
  const double n = std::max(1, row.states);
  row.degenerate_fraction = degenerate / n;
  row.detection_ratio = correct / n;
  if (degenerate > 0) row.mean_a_degenerate = sum_degenerate / degenerate;
  if (other > 0) row.mean_a_other = sum_other / other;
  const double ratio_degenerate = degenerate > 0 ? correct_degenerate / double(degenerate) : -1.0;
  const double ratio_other = other > 0 ? correct_other / double(other) : -1.0;
  if (ratio_degenerate >= 0.0 && ratio_other >= 0.0) {
    row.balanced_accuracy = 0.5 * (ratio_degenerate + ratio_other);
  } else {
    row.balanced_accuracy = std::max(ratio_degenerate, ratio_other);
  }
  return row;
}

}  // namespace

Result<ProbeResult> RunSeparabilityProbe(const ProbeOptions& options) {
  if (options.train_scenes.empty()) return Error{"probe: no training scene"};
  if (options.actions.empty() || options.episodes < 2) {
    return Error{"probe: needs at least one action and two episodes (one is held out)"};
  }
  if (options.epochs < 1 || options.minibatch < 1 || !(options.learning_rate > 0.0)) {
    return Error{"probe: epochs, minibatch and learning rate must be positive"};
  }
  Result<std::vector<ProbeEpisode>> episodes = RecordAll(options);
  if (!episodes) return episodes.error();

  torch::set_num_threads(std::max(1, options.workers));
  torch::manual_seed(options.seed);
  nn::DoaNet net;
  if (!options.init_model.empty()) {
    try {
      torch::load(net, options.init_model);
    } catch (const std::exception& e) {
      return Error{options.init_model + ": cannot load the model: " + e.what()};
    }
  }
  if (options.freeze_backbone) {
    for (torch::Tensor p : net->BackboneParameters()) p.set_requires_grad(false);
  }
  std::vector<torch::Tensor> trainable;
  for (torch::Tensor p : net->NeckParameters()) trainable.push_back(p);
  for (torch::Tensor p : net->PolicyHeadParameters()) trainable.push_back(p);
  if (!options.freeze_backbone) {
    for (torch::Tensor p : net->BackboneParameters()) trainable.push_back(p);
  }

  // The fit set: even episodes of the training scenes.
  std::vector<const nn::TokenPair*> fit_observations;
  std::vector<float> fit_labels;
  for (const ProbeEpisode& e : *episodes) {
    if (SplitName(e.job) != "fit") continue;
    for (std::size_t i = 0; i < e.observations.size(); ++i) {
      fit_observations.push_back(&e.observations[i]);
      fit_labels.push_back(e.labels[i]);
    }
  }
  const auto n_fit = static_cast<std::int64_t>(fit_observations.size());
  if (n_fit == 0) return Error{"probe: no state recorded in the training scenes"};
  const double positives = std::accumulate(fit_labels.begin(), fit_labels.end(), 0.0);
  if (positives == 0.0 || positives == static_cast<double>(n_fit)) {
    return Error{"probe: the training scenes' labels are all one class; add a scene of the other"};
  }
  // Classes weighted to equal total weight, so the scene mix does not decide the threshold.
  const torch::Tensor pos_weight =
      torch::full({1}, static_cast<float>((static_cast<double>(n_fit) - positives) / positives));
  const torch::Tensor tokens = StackObservations(fit_observations);
  const torch::Tensor targets = torch::from_blob(fit_labels.data(), {n_fit}).clone();

  ProbeResult result;
  result.fit_states = static_cast<int>(n_fit);
  torch::optim::Adam optimizer(trainable, torch::optim::AdamOptions(options.learning_rate));
  std::mt19937_64 shuffle(options.seed);
  std::vector<std::int64_t> order(static_cast<std::size_t>(n_fit));
  std::iota(order.begin(), order.end(), 0);
  net->train();
  for (int epoch = 0; epoch < options.epochs; ++epoch) {
    std::shuffle(order.begin(), order.end(), shuffle);
    double loss_sum = 0.0;
    int batches = 0;
    for (std::int64_t start = 0; start < n_fit; start += options.minibatch) {
      const std::int64_t end = std::min<std::int64_t>(n_fit, start + options.minibatch);
      const torch::Tensor index = torch::tensor(
          std::vector<std::int64_t>(order.begin() + start, order.begin() + end), torch::kLong);
      const torch::Tensor logit = net->forward(tokens.index_select(0, index)).logit;
      const torch::Tensor loss = torch::binary_cross_entropy_with_logits(
          logit, targets.index_select(0, index), {}, pos_weight);
      optimizer.zero_grad();
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>();
      ++batches;
    }
    const double mean_loss = loss_sum / std::max(1, batches);
    if (epoch == 0) result.first_epoch_loss = mean_loss;
    result.last_epoch_loss = mean_loss;
    if (!options.quiet && (epoch % 10 == 0 || epoch + 1 == options.epochs)) {
      std::fprintf(stderr, "probe: epoch %d/%d  loss %.4f\n", epoch + 1, options.epochs, mean_loss);
    }
  }

  // Score every (scene, split, a) group with the fitted network.
  net->eval();
  torch::NoGradGuard no_grad;
  std::map<std::tuple<std::string, std::string, double>,
           std::pair<std::vector<float>, std::vector<std::uint8_t>>>
      groups;
  std::vector<std::tuple<std::string, std::string, double>> group_order;
  for (const ProbeEpisode& e : *episodes) {
    std::vector<const nn::TokenPair*> observations;
    for (const nn::TokenPair& o : e.observations) observations.push_back(&o);
    const torch::Tensor a = net->forward(StackObservations(observations)).a.contiguous();
    const auto key = std::make_tuple(e.job.scene, SplitName(e.job), e.job.a);
    if (groups.find(key) == groups.end()) group_order.push_back(key);
    auto& [predicted, labels] = groups[key];
    const float* data = a.data_ptr<float>();
    predicted.insert(predicted.end(), data, data + a.size(0));
    labels.insert(labels.end(), e.labels.begin(), e.labels.end());
  }
  for (const auto& key : group_order) {
    const auto& [predicted, labels] = groups[key];
    result.rows.push_back(
        Score(std::get<0>(key), std::get<1>(key), std::get<2>(key), predicted, labels));
  }
  return result;
}

std::string FormatProbe(const ProbeResult& result) {
  std::string out = fmt::format(
      "fitted on {} states: loss {:.4f} (first epoch) -> {:.4f} (last)\n\n"
      "| scene | split | driven a | states | labelled degenerate | detection (a > 0.75) | "
      "balanced | mean a degenerate | mean a other |\n|---|---|---|---|---|---|---|---|---|\n",
      result.fit_states, result.first_epoch_loss, result.last_epoch_loss);
  auto mean = [](double v) { return v < 0.0 ? std::string("–") : fmt::format("{:.3f}", v); };
  for (const ProbeRow& r : result.rows) {
    out += fmt::format("| {} | {} | {:.2f} | {} | {:.3f} | {:.3f} | {:.3f} | {} | {} |\n", r.scene,
                       r.split, r.a, r.states, r.degenerate_fraction, r.detection_ratio,
                       r.balanced_accuracy, mean(r.mean_a_degenerate), mean(r.mean_a_other));
  }
  return out;
}

}  // namespace doa::train
