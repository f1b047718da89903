// The policy's action distribution (documented in nn/train/README.md, "Action"): a Gaussian on
// the network's pre-sigmoid logit, u ~ N(μ, σ²) with μ = DoaNet's logit, and a = sigmoid(u)
// applied to the filter. The robot runs the mean, a = sigmoid(μ) — exactly what the engines
// compute. σ is not learned: it follows a geometric schedule over each training stage (from
// sigma_start to sigma_end), which keeps exploration deterministic and independent of the
// reward's scale. The log-probability is that of u (the change of variables to a adds a term
// that does not depend on the policy's parameters, so PPO's ratio is the same).
#pragma once

#include <cmath>
#include <numbers>

namespace doa::train {

struct ExplorationSchedule {
  double sigma_start = 1.0;
  double sigma_end = 0.2;
  // σ at progress ∈ [0, 1] through a stage.
  double SigmaAt(double progress) const {
    const double p = progress < 0.0 ? 0.0 : (progress > 1.0 ? 1.0 : progress);
    return sigma_start * std::pow(sigma_end / sigma_start, p);
  }
};

inline double Sigmoid(double u) { return 1.0 / (1.0 + std::exp(-u)); }

// log N(u; μ, σ²).
inline double GaussianLogProb(double u, double mu, double sigma) {
  const double z = (u - mu) / sigma;
  return -0.5 * z * z - std::log(sigma) - 0.5 * std::log(2.0 * std::numbers::pi);
}

}  // namespace doa::train
