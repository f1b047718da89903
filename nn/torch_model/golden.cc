#include "nn/torch_model/golden.h"

#include <array>
#include <cstdio>
#include <random>
#include <vector>

#include "common/atomic_file.h"
#include "common/pose2d.h"
#include "nn/engine/calibrate.h"
#include "nn/engine/normalize.h"
#include "nn/torch_model/doa_torch_model.h"
#include "nn/weights/network_file.h"

namespace doa::nn {
namespace {

// One update's clouds as a filter produces them: p_u spread around the robot pose, p_z the
// scan-matched poses, pulled by a common offset (large in a degenerate corridor) plus noise.
TokenInput RandomToken(std::mt19937_64& prng) {
  std::uniform_real_distribution<double> position(-20.0, 20.0);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159);
  std::uniform_real_distribution<double> spread(0.005, 0.3);
  std::uniform_real_distribution<double> offset(-0.4, 0.4);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Pose2D robot{position(prng), position(prng), angle(prng)};
  const double sigma_u = spread(prng);
  const double sigma_z = spread(prng) * 0.5;
  const double shift_x = offset(prng);
  const double shift_y = offset(prng);
  std::array<Pose2D, kParticles> motion;
  std::array<Pose2D, kParticles> matched;
  for (std::size_t i = 0; i < kParticles; ++i) {
    motion[i] = {robot.x_m + sigma_u * unit(prng), robot.y_m + sigma_u * unit(prng),
                 robot.yaw_rad + 0.05 * unit(prng)};
    matched[i] = {motion[i].x_m + shift_x + sigma_z * unit(prng),
                  motion[i].y_m + shift_y + sigma_z * unit(prng), motion[i].yaw_rad};
  }
  return BuildToken(motion, matched, kDefaultInputScalePerM);
}

std::vector<TokenPair> RandomPairs(std::mt19937_64& prng, int count) {
  std::vector<TokenPair> pairs(static_cast<std::size_t>(count));
  for (TokenPair& p : pairs) {
    p.previous = RandomToken(prng);
    p.current = RandomToken(prng);
  }
  return pairs;
}

void AppendValue(std::string* out, double v) {
  char text[32];
  std::snprintf(text, sizeof text, " %.9g", static_cast<double>(static_cast<float>(v)));
  *out += text;
}

}  // namespace

Status GenerateGoldens(const GoldenOptions& options) {
  if (options.cases < 1 || options.calibration_samples < 1) {
    return Error{"golden: cases and calibration_samples must be positive"};
  }
  torch::set_num_threads(1);  // one thread: the same sums in the same order on every run
  torch::manual_seed(options.seed);
  DoaNet net;
  {
    // Round every parameter to f16 so the f16 file holds exactly the weights torch evaluates.
    torch::NoGradGuard no_grad;
    for (torch::Tensor& p : net->parameters()) p.copy_(p.to(torch::kHalf).to(torch::kFloat));
  }
  NetworkWeights weights = ToNetworkWeights(*net);
  weights.metadata.normalization_id = kFixedScaleNormalization;
  weights.metadata.input_scale_per_m = kDefaultInputScalePerM;

  std::mt19937_64 prng(options.seed);
  const std::vector<TokenPair> calibration = RandomPairs(prng, options.calibration_samples);
  const std::vector<TokenPair> cases = RandomPairs(prng, options.cases);
  CalibrateActivationScales(calibration, &weights);

  // Torch's outputs in double precision: the reference the float engine must match to 1e-5.
  torch::Tensor tokens = torch::empty({options.cases, kTokens, kTokenInputs}, torch::kDouble);
  auto access = tokens.accessor<double, 3>();
  for (std::size_t c = 0; c < cases.size(); ++c) {
    for (std::size_t v = 0; v < kTokenInputs; ++v) {
      const auto ci = static_cast<std::int64_t>(c);
      const auto vi = static_cast<std::int64_t>(v);
      access[ci][0][vi] = static_cast<double>(cases[c].previous.values[v]);
      access[ci][1][vi] = static_cast<double>(cases[c].current.values[v]);
    }
  }
  net->to(torch::kDouble);
  DoaNetOutput out;
  {
    torch::NoGradGuard no_grad;
    out = net->forward(tokens);
  }
  std::string text = "# DOA network golden cases (nn/torch_model/golden.cc), seed " +
                     std::to_string(options.seed) + ", weights " + kGoldenWeightsFile + "\n" +
                     "# per line: a logit critic_value previous_token[120] current_token[120]\n";
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const auto ci = static_cast<std::int64_t>(c);
    std::string line;
    AppendValue(&line, out.a[ci].item<double>());
    AppendValue(&line, out.logit[ci].item<double>());
    AppendValue(&line, out.value[ci].item<double>());
    for (const float v : cases[c].previous.values) AppendValue(&line, static_cast<double>(v));
    for (const float v : cases[c].current.values) AppendValue(&line, static_cast<double>(v));
    text += line.substr(1) + "\n";  // drop the leading separator
  }
  const std::string dir = options.output_dir + "/";
  if (Status s = WriteNetworkFile(dir + kGoldenWeightsFile, weights, DType::kF16); !s) return s;
  return WriteFileAtomically(dir + kGoldenCasesFile, text);
}

}  // namespace doa::nn
