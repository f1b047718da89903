#include "nn/train/ppo.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <random>

namespace doa::train {

std::string AdvantageGroupsName(AdvantageGroups groups) {
  switch (groups) {
    case AdvantageGroups::kBatch:
      return "batch";
    case AdvantageGroups::kScene:
      return "scene";
    case AdvantageGroups::kLabel:
      return "label";
  }
  return "batch";
}

bool ParseAdvantageGroups(const std::string& name, AdvantageGroups& out) {
  for (const AdvantageGroups g :
       {AdvantageGroups::kBatch, AdvantageGroups::kScene, AdvantageGroups::kLabel}) {
    if (name == AdvantageGroupsName(g)) {
      out = g;
      return true;
    }
  }
  return false;
}

std::vector<float> NormalizeAdvantagesPerGroup(std::span<const double> advantage,
                                               std::span<const int> group) {
  struct Moments {
    double sum = 0.0;
    double sum_squares = 0.0;
    int count = 0;
  };
  std::map<int, Moments> moments;
  for (std::size_t i = 0; i < advantage.size(); ++i) {
    Moments& m = moments[group[i]];
    m.sum += advantage[i];
    ++m.count;
  }
  for (std::size_t i = 0; i < advantage.size(); ++i) {
    Moments& m = moments[group[i]];
    const double d = advantage[i] - m.sum / m.count;
    m.sum_squares += d * d;
  }
  std::vector<float> out(advantage.size());
  for (std::size_t i = 0; i < advantage.size(); ++i) {
    const Moments& m = moments[group[i]];
    const double stddev = std::sqrt(m.sum_squares / m.count) + 1e-8;
    out[i] = static_cast<float>((advantage[i] - m.sum / m.count) / stddev);
  }
  return out;
}

torch::Tensor StackObservations(const std::vector<const nn::TokenPair*>& observations) {
  const auto n = static_cast<std::int64_t>(observations.size());
  torch::Tensor tokens = torch::empty({n, nn::kTokens, nn::kTokenInputs}, torch::kFloat);
  float* data = tokens.data_ptr<float>();
  for (const nn::TokenPair* o : observations) {
    data = std::copy(o->previous.values.begin(), o->previous.values.end(), data);
    data = std::copy(o->current.values.begin(), o->current.values.end(), data);
  }
  return tokens;
}

PpoLearner::PpoLearner(DoaNet policy, DoaNet critic, const PpoConfig& config,
                       std::vector<torch::Tensor> parameters)
    : policy_(std::move(policy)),
      critic_(std::move(critic)),
      config_(config),
      parameters_(std::move(parameters)) {
  optimizer_ = std::make_unique<torch::optim::Adam>(
      parameters_, torch::optim::AdamOptions(config_.learning_rate));
}

torch::Tensor PpoLearner::Values(const torch::Tensor& tokens, const DoaNetOutput& policy_out) {
  if (critic_.is_empty()) return policy_out.value;
  return critic_->forward(tokens).value;
}

PpoStats PpoLearner::Update(const std::vector<EpisodeRecord>& episodes, double sigma,
                            std::uint64_t shuffle_seed) {
  PpoStats stats;
  std::vector<const nn::TokenPair*> observations;
  std::vector<float> u, rewards;
  std::vector<int> group;  // advantage normalisation group of each transition
  std::map<std::string, int> scene_group;
  std::vector<std::int64_t> episode_end;  // exclusive end index of each episode
  std::vector<const nn::TokenPair*> finals;
  std::vector<std::int64_t> final_of_episode;  // index into finals or -1
  for (const EpisodeRecord& e : episodes) {
    const int scene =
        scene_group.emplace(e.task.scenario, static_cast<int>(scene_group.size())).first->second;
    for (const Transition& t : e.transitions) {
      observations.push_back(&t.observation);
      u.push_back(t.u);
      rewards.push_back(t.reward);
      switch (config_.advantage_groups) {
        case AdvantageGroups::kBatch:
          group.push_back(0);
          break;
        case AdvantageGroups::kScene:
          group.push_back(scene);
          break;
        case AdvantageGroups::kLabel:
          group.push_back(t.degenerate ? 1 : 0);
          break;
      }
    }
    episode_end.push_back(static_cast<std::int64_t>(observations.size()));
    if (e.has_final_observation) {
      final_of_episode.push_back(static_cast<std::int64_t>(finals.size()));
      finals.push_back(&e.final_observation);
    } else {
      final_of_episode.push_back(-1);
    }
  }
  const auto n = static_cast<std::int64_t>(observations.size());
  stats.transitions = static_cast<int>(n);
  if (n == 0) return stats;
  const torch::Tensor tokens = StackObservations(observations);
  const torch::Tensor actions = torch::from_blob(u.data(), {n}, torch::kFloat).clone();
  const double value_unit = config_.scale_values ? 1.0 / (1.0 - config_.gamma) : 1.0;

  // Old policy and values, and the advantages (computed once, as PPO prescribes).
  torch::Tensor old_mu, old_values, final_values;
  {
    torch::NoGradGuard no_grad;
    const DoaNetOutput out = policy_->forward(tokens);
    old_mu = out.logit.clone();
    old_values = (Values(tokens, out) * value_unit).clone();
    if (!finals.empty()) {
      const torch::Tensor final_tokens = StackObservations(finals);
      final_values = Values(final_tokens, policy_->forward(final_tokens)) * value_unit;
    }
  }
  std::vector<double> advantage(static_cast<std::size_t>(n));
  std::vector<double> target(static_cast<std::size_t>(n));
  const auto v = old_values.accessor<float, 1>();
  std::int64_t begin = 0;
  for (std::size_t e = 0; e < episode_end.size(); ++e) {
    const std::int64_t end = episode_end[e];
    double next_advantage = 0.0;
    double next_return = 0.0;
    for (std::int64_t t = end - 1; t >= begin; --t) {
      const auto ti = static_cast<std::size_t>(t);
      if (!config_.use_critic) {
        // Discounted return-to-go (no bootstrap): REINFORCE with PPO's clipping.
        next_return = static_cast<double>(rewards[ti]) + config_.gamma * next_return;
        advantage[ti] = next_return;
        target[ti] = next_return;
        continue;
      }
      double next_value;
      if (t + 1 < end) {
        next_value = static_cast<double>(v[t + 1]);
      } else if (final_of_episode[e] >= 0) {
        next_value = final_values[final_of_episode[e]].item<double>();
      } else {
        // The route ended (not a failure): the best guess of what would follow is V(s) itself.
        next_value = static_cast<double>(v[t]);
      }
      const double delta =
          static_cast<double>(rewards[ti]) + config_.gamma * next_value - static_cast<double>(v[t]);
      const double gae =
          delta + (t + 1 < end ? config_.gamma * config_.gae_lambda * next_advantage : 0.0);
      advantage[ti] = gae;
      target[ti] = gae + static_cast<double>(v[t]);
      next_advantage = gae;
    }
    begin = end;
  }
  stats.mean_advantage =
      std::accumulate(advantage.begin(), advantage.end(), 0.0) / static_cast<double>(n);
  std::vector<float> adv_norm = NormalizeAdvantagesPerGroup(advantage, group);
  std::vector<float> target_units(target.size());
  for (std::size_t i = 0; i < target.size(); ++i) {
    target_units[i] = static_cast<float>(target[i] / value_unit);
  }
  const torch::Tensor adv_t = torch::from_blob(adv_norm.data(), {n}, torch::kFloat).clone();
  const torch::Tensor target_t = torch::from_blob(target_units.data(), {n}, torch::kFloat).clone();
  {
    // Explained variance of the old values against their targets (critic health).
    const torch::Tensor tv = target_t * value_unit;
    const double var_t = tv.var(false).item<double>();
    stats.explained_variance =
        var_t > 0.0 ? 1.0 - (tv - old_values).var(false).item<double>() / var_t : 0.0;
  }
  const torch::Tensor old_logp = -0.5 * ((actions - old_mu) / sigma).pow(2) - std::log(sigma) -
                                 0.5 * std::log(2.0 * std::numbers::pi);

  std::vector<std::int64_t> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 shuffle(shuffle_seed);
  int minibatches = 0;
  bool stop = false;
  int kl_samples = 0;
  for (int epoch = 0; epoch < config_.epochs && !stop; ++epoch) {
    std::shuffle(order.begin(), order.end(), shuffle);
    for (std::int64_t start = 0; start < n; start += config_.minibatch) {
      const std::int64_t count = std::min<std::int64_t>(config_.minibatch, n - start);
      const torch::Tensor index =
          torch::from_blob(order.data() + start, {count}, torch::kLong).clone();
      const torch::Tensor mb_tokens = tokens.index_select(0, index);
      const DoaNetOutput out = policy_->forward(mb_tokens);
      const torch::Tensor logp =
          -0.5 * ((actions.index_select(0, index) - out.logit) / sigma).pow(2) - std::log(sigma) -
          0.5 * std::log(2.0 * std::numbers::pi);
      const torch::Tensor log_ratio = logp - old_logp.index_select(0, index);
      const torch::Tensor ratio = torch::exp(log_ratio);
      double minibatch_kl = 0.0;
      {
        torch::NoGradGuard no_grad;
        minibatch_kl = ((ratio - 1.0) - log_ratio).mean().item<double>();
      }
      stats.approx_kl += minibatch_kl;  // also the one that stops the batch, so the log shows it
      ++kl_samples;
      if (config_.target_kl > 0.0 && minibatch_kl > 1.5 * config_.target_kl) {
        stop = true;
        break;
      }
      const torch::Tensor adv = adv_t.index_select(0, index);
      const torch::Tensor surrogate = torch::min(
          ratio * adv, torch::clamp(ratio, 1.0 - config_.clip, 1.0 + config_.clip) * adv);
      const torch::Tensor policy_loss = -surrogate.mean();
      torch::Tensor loss = policy_loss;
      if (config_.logit_bound > 0.0) {
        loss = loss + torch::relu(out.logit.abs() - config_.logit_bound).pow(2).mean();
      }
      torch::Tensor value_loss = torch::zeros({});
      if (config_.use_critic) {
        value_loss = (Values(mb_tokens, out) - target_t.index_select(0, index)).pow(2).mean();
        loss = loss + config_.value_coefficient * value_loss;
      }
      optimizer_->zero_grad();
      loss.backward();
      torch::nn::utils::clip_grad_norm_(parameters_, config_.max_grad_norm);
      optimizer_->step();
      {
        torch::NoGradGuard no_grad;
        stats.clip_fraction +=
            ((ratio - 1.0).abs() > config_.clip).to(torch::kFloat).mean().item<double>();
        stats.policy_loss += policy_loss.item<double>();
        stats.value_loss += value_loss.item<double>();
      }
      ++minibatches;
    }
  }
  stats.minibatches = minibatches;
  if (kl_samples > 0) stats.approx_kl /= kl_samples;
  if (minibatches > 0) {
    stats.policy_loss /= minibatches;
    stats.value_loss /= minibatches;
    stats.clip_fraction /= minibatches;
  }
  return stats;
}

}  // namespace doa::train
