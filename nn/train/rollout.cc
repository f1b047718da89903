#include "nn/train/rollout.h"

#include <torch/torch.h>

#include <map>
#include <random>
#include <thread>

#include "common/monotonic_clock.h"
#include "nn/torch_model/doa_torch_model.h"
#include "nn/train/action_distribution.h"

namespace doa::train {

using nn::DoaNet;

double EpisodeRecord::MeanA() const {
  double sum = 0.0;
  for (const Transition& t : transitions) sum += static_cast<double>(t.applied_a);
  return transitions.empty() ? 0.0 : sum / static_cast<double>(transitions.size());
}

double EpisodeRecord::DetectionRatio(double threshold) const {
  int correct = 0;
  for (const Transition& t : transitions) {
    correct += ((static_cast<double>(t.applied_a) > threshold) == t.degenerate) ? 1 : 0;
  }
  return transitions.empty() ? 0.0 : correct / static_cast<double>(transitions.size());
}

double EpisodeRecord::DegenerateFraction() const {
  int degenerate = 0;
  for (const Transition& t : transitions) degenerate += t.degenerate;
  return transitions.empty() ? 0.0 : degenerate / static_cast<double>(transitions.size());
}

struct RolloutPool::Worker {
  DoaNet net;
  std::map<std::string, std::unique_ptr<Environment>> environments;

  Result<Environment*> EnvironmentFor(const std::string& scenario, const EnvironmentOptions& base) {
    auto it = environments.find(scenario);
    if (it != environments.end()) return it->second.get();
    EnvironmentOptions options = base;
    options.scenario = scenario;
    Result<std::unique_ptr<Environment>> env = Environment::Create(options);
    if (!env) return env.error();
    Environment* raw = env->get();
    environments.emplace(scenario, std::move(*env));
    return raw;
  }

  float MeanLogit(const nn::TokenPair& observation) {
    torch::Tensor tokens = torch::empty({1, nn::kTokens, nn::kTokenInputs}, torch::kFloat);
    float* data = tokens.data_ptr<float>();
    std::copy(observation.previous.values.begin(), observation.previous.values.end(), data);
    std::copy(observation.current.values.begin(), observation.current.values.end(),
              data + nn::kTokenInputs);
    return net->forward(tokens).logit.item<float>();
  }

  Status RunEpisode(const EpisodeTask& task, const EnvironmentOptions& base, EpisodeRecord* out) {
    const std::int64_t t0 = MonotonicNowNs();
    Result<Environment*> env_or = EnvironmentFor(task.scenario, base);
    if (!env_or) return env_or.error();
    Environment& env = **env_or;
    if (Status s = env.Reset(task.spec); !s.ok()) return s;
    std::mt19937_64 noise(task.noise_seed);
    std::normal_distribution<double> unit(0.0, 1.0);
    out->task = task;
    out->transitions.reserve(static_cast<std::size_t>(base.episode_steps));
    StepResult step;
    do {
      Transition t;
      t.observation = env.Observation();
      t.mu = MeanLogit(t.observation);
      const double mu = static_cast<double>(t.mu);
      const double u = task.deterministic ? mu : mu + task.sigma * unit(noise);
      t.u = static_cast<float>(u);
      step = env.Step(Sigmoid(static_cast<double>(t.u)));
      t.reward = static_cast<float>(step.reward.total);
      t.degenerate = step.degenerate;
      t.applied_a = static_cast<float>(step.applied_a);
      out->transitions.push_back(t);
      RewardTerms& s = out->reward_sum;
      s.covariance += step.reward.covariance;
      s.score += step.reward.score;
      s.neff += step.reward.neff;
      s.smoothness += step.reward.smoothness;
      s.gain += step.reward.gain;
      s.action += step.reward.action;
      s.error += step.reward.error;
      s.regret += step.reward.regret;
      s.regret_m += step.reward.regret_m;
      s.total += step.reward.total;
      s.error_gain_m += step.reward.error_gain_m;
      out->final_error_m = step.reward.chosen_error_m;
    } while (!step.done);
    if (step.has_next_observation) {
      out->has_final_observation = true;
      out->final_observation = env.Observation();
    }
    out->wall_s = static_cast<double>(MonotonicNowNs() - t0) * 1e-9;
    return Status::Ok();
  }
};

RolloutPool::RolloutPool(int workers, const EnvironmentOptions& base) : base_(base) {
  for (int w = 0; w < std::max(1, workers); ++w) workers_.push_back(std::make_unique<Worker>());
}

RolloutPool::~RolloutPool() = default;

int RolloutPool::workers() const { return static_cast<int>(workers_.size()); }

Result<std::vector<EpisodeRecord>> RolloutPool::Run(const nn::NetworkWeights& policy,
                                                    std::span<const EpisodeTask> tasks) {
  std::vector<EpisodeRecord> records(tasks.size());
  std::vector<Status> status(tasks.size());
  for (auto& worker : workers_) nn::LoadNetworkWeights(policy, *worker->net);
  const std::size_t count = workers_.size();
  std::vector<std::thread> threads;
  for (std::size_t w = 0; w < count; ++w) {
    threads.emplace_back([&, w] {
      torch::NoGradGuard no_grad;  // thread-local: inference only in the workers
      for (std::size_t i = w; i < tasks.size(); i += count) {
        status[i] = workers_[w]->RunEpisode(tasks[i], base_, &records[i]);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (const Status& s : status) {
    if (!s.ok()) return s.error();
  }
  return records;
}

}  // namespace doa::train
