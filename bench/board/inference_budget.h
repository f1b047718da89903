// Cost per call of the DOA network engines (nn/engine): the float engine (blocked/NEON kernels,
// and the plain reference kernels for comparison) and the fixed-point engine, each as a full
// Infer (both tokens encoded) and as the per-update path the filter runs (Encode the current
// token, Decide with the previous token's cached features).
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "bench/board/call_stats.h"
#include "nn/engine/calibrate.h"
#include "nn/engine/network_weights.h"

namespace doa::board {

// Particle clouds like a filter update's (p_u spread ~5 cm, p_z shifted along the heading by up
// to 10 cm) through nn::BuildToken, seeded: consecutive pairs share the previous token.
std::vector<nn::TokenPair> MakeInferenceInputs(std::size_t count, float input_scale_per_m,
                                               std::mt19937& prng);

// Weights initialised like torch's nn.Linear (uniform ±1/√inputs), seeded, calibrated on
// `samples` so that the fixed-point engine can be built. For when no trained .doaw is given:
// the engines' instruction counts do not depend on the weight values.
std::unique_ptr<nn::NetworkWeights> MakeRandomWeights(std::span<const nn::TokenPair> samples,
                                                      std::mt19937& prng);

// Rows for the table; `clock_overhead` is subtracted from every sample. An error (weights that
// cannot be quantised) is a row-less result with the message in *error.
std::vector<BudgetRow> MeasureInference(const nn::NetworkWeights& weights,
                                        std::span<const nn::TokenPair> inputs,
                                        std::int64_t clock_overhead, std::string* error);

}  // namespace doa::board
