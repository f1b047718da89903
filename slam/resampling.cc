#include "slam/resampling.h"

#include <algorithm>
#include <cmath>

namespace doa::slam {

double NormaliseLogWeights(std::span<const double> log_weights, double ogain,
                           std::span<double> weights_out) {
  const std::size_t n = log_weights.size();
  if (n == 0) return 0.0;
  const double gain = 1.0 / (ogain * static_cast<double>(n));
  const double lmax = *std::max_element(log_weights.begin(), log_weights.end());
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    weights_out[i] = std::exp(gain * (log_weights[i] - lmax));
    sum += weights_out[i];
  }
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    weights_out[i] /= sum;
    sum_sq += weights_out[i] * weights_out[i];
  }
  return 1.0 / sum_sq;
}

void LowVarianceResample(std::span<const double> weights, double u,
                         std::span<std::uint32_t> indices_out) {
  const std::size_t n = indices_out.size();
  if (n == 0 || weights.empty()) return;
  const double interval = 1.0 / static_cast<double>(n);
  double target = u * interval;
  double cumulative = 0.0;
  std::size_t out = 0;
  for (std::size_t i = 0; i < weights.size() && out < n; ++i) {
    cumulative += weights[i];
    while (cumulative > target && out < n) {
      indices_out[out++] = static_cast<std::uint32_t>(i);
      target += interval;
    }
  }
  // Rounding can leave the last pointer(s) just past the total; they belong to the last particle.
  while (out < n) indices_out[out++] = static_cast<std::uint32_t>(weights.size() - 1);
}

}  // namespace doa::slam
