// Weight normalisation, Neff and GMapping's low-variance (systematic) resampling.
#pragma once

#include <cstdint>
#include <span>

namespace doa::slam {

// w_i ∝ exp(gain · (l_i − l_max)) with gain = 1 / (ogain · N) (GMapping's normalize()); writes the
// normalised weights and returns Neff = 1 / Σ w_i².
double NormaliseLogWeights(std::span<const double> log_weights, double ogain,
                           std::span<double> weights_out);

// Systematic resampling with one offset u ∈ [0, 1): N evenly spaced pointers into the cumulative
// weights. `weights` must sum to 1; indices_out has N entries and comes out non-decreasing.
void LowVarianceResample(std::span<const double> weights, double u,
                         std::span<std::uint32_t> indices_out);

}  // namespace doa::slam
