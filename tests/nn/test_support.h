// Helpers shared by the nn tests: seeded random networks and the golden cases reader.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/result.h"
#include "nn/engine/calibrate.h"
#include "nn/engine/network_weights.h"

namespace doa::nn::testing {

// torch-like initialisation U(−1/√fan_in, 1/√fan_in), normalisation 1, calibrated on `samples`.
std::unique_ptr<NetworkWeights> RandomNetwork(std::mt19937& prng,
                                              const std::vector<TokenPair>& samples);
TokenInput RandomTokenInput(std::mt19937& prng, float magnitude = 3.0F);
std::vector<TokenPair> RandomTokenPairs(std::mt19937& prng, int count);

struct GoldenCase {
  double a = 0.0;
  double logit = 0.0;
  double value = 0.0;
  TokenPair tokens;
};

// tests/nn/data/golden_cases.txt (written by doa-nn-golden).
Result<std::vector<GoldenCase>> ReadGoldenCases(const std::string& path);

std::string GoldenDir();  // <source>/tests/nn/data

}  // namespace doa::nn::testing
