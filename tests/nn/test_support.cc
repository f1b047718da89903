#include "tests/nn/test_support.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "common/source_paths.h"

namespace doa::nn::testing {

std::unique_ptr<NetworkWeights> RandomNetwork(std::mt19937& prng,
                                              const std::vector<TokenPair>& samples) {
  auto weights = std::make_unique<NetworkWeights>();
  for (std::size_t l = 0; l < kLayers.size(); ++l) {
    const float bound = 1.0F / std::sqrt(static_cast<float>(kLayers[l].inputs));
    std::uniform_real_distribution<float> uniform(-bound, bound);
    const LayerView view = Layer(*weights, l);
    for (float& w : view.weight) w = uniform(prng);
    for (float& b : view.bias) b = uniform(prng);
  }
  weights->metadata.normalization_id = 1;
  weights->metadata.input_scale_per_m = 10.0F;
  CalibrateActivationScales(samples, weights.get());
  return weights;
}

TokenInput RandomTokenInput(std::mt19937& prng, float magnitude) {
  std::uniform_real_distribution<float> uniform(-magnitude, magnitude);
  TokenInput token;
  for (float& v : token.values) v = uniform(prng);
  return token;
}

std::vector<TokenPair> RandomTokenPairs(std::mt19937& prng, int count) {
  std::vector<TokenPair> pairs(static_cast<std::size_t>(count));
  for (TokenPair& p : pairs) {
    p.current = RandomTokenInput(prng);
    p.previous = RandomTokenInput(prng);
  }
  return pairs;
}

Result<std::vector<GoldenCase>> ReadGoldenCases(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{"cannot open " + path};
  std::vector<GoldenCase> cases;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    GoldenCase c;
    fields >> c.a >> c.logit >> c.value;
    for (float& v : c.tokens.previous.values) fields >> v;
    for (float& v : c.tokens.current.values) fields >> v;
    std::string extra;
    if (fields.fail() || (fields >> extra)) {
      return Error{path + ":" + std::to_string(line_number) + ": expected 243 numbers"};
    }
    cases.push_back(c);
  }
  return cases;
}

std::string GoldenDir() { return std::string(doa::SourceDirectory()) + "/tests/nn/data"; }

}  // namespace doa::nn::testing
