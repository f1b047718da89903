#include "bench/board/inference_budget.h"

#include <array>
#include <cmath>
#include <numbers>

#include "bench/board/instruction_clock.h"
#include "common/pose2d.h"
#include "nn/engine/fixed_engine.h"
#include "nn/engine/float_engine.h"
#include "nn/engine/normalize.h"
#include "nn/engine/quantize.h"

namespace doa::board {
namespace {

using Cloud = std::array<Pose2D, nn::kParticles>;

// One update's clouds around a pose: p_u scattered by the motion noise, p_z = p_u moved by a
// common scan-matching correction plus a little per-particle spread.
nn::TokenInput MakeToken(std::mt19937& prng, float input_scale_per_m) {
  std::normal_distribution<double> spread(0.0, 0.05);
  std::normal_distribution<double> yaw_spread(0.0, 0.02);
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> correction(-0.1, 0.1);
  const Pose2D centre{correction(prng) * 50.0, correction(prng) * 50.0, heading(prng)};
  const double shift_x = correction(prng);
  const double shift_y = correction(prng) * 0.3;
  Cloud motion{};
  Cloud matched{};
  for (int i = 0; i < nn::kParticles; ++i) {
    const auto k = static_cast<std::size_t>(i);
    motion[k] = Compose(centre, Pose2D{spread(prng), spread(prng), yaw_spread(prng)});
    matched[k] =
        Compose(motion[k], Pose2D{shift_x + 0.2 * spread(prng), shift_y + 0.2 * spread(prng), 0.0});
  }
  return nn::BuildToken(motion, matched, input_scale_per_m);
}

template <class Fn>
BudgetRow Measure(const std::string& what, std::span<const nn::TokenPair> inputs,
                  std::int64_t overhead, std::int64_t target, const std::string& note, Fn&& call) {
  CallStats stats(inputs.size());
  volatile float sink = 0.0F;  // keeps every result alive
  // Warm-up: caches, page faults of the packed weights, lazily initialised tables.
  for (std::size_t i = 0; i < std::min<std::size_t>(inputs.size(), 5); ++i) sink = call(inputs[i]);
  for (const nn::TokenPair& pair : inputs) {
    const std::int64_t start = ClockNs();
    const float a = call(pair);
    const std::int64_t end = ClockNs();
    sink = a;
    stats.Add(end - start - overhead);
  }
  static_cast<void>(sink);
  return BudgetRow{what, stats.Summarize(), target, note};
}

constexpr std::int64_t kInferenceTarget = 1'000'000;  // design: <= 1 M instructions per call

}  // namespace

std::vector<nn::TokenPair> MakeInferenceInputs(std::size_t count, float input_scale_per_m,
                                               std::mt19937& prng) {
  std::vector<nn::TokenPair> pairs(count);
  nn::TokenInput previous = MakeToken(prng, input_scale_per_m);
  for (nn::TokenPair& pair : pairs) {
    pair.previous = previous;
    pair.current = MakeToken(prng, input_scale_per_m);
    previous = pair.current;
  }
  return pairs;
}

std::unique_ptr<nn::NetworkWeights> MakeRandomWeights(std::span<const nn::TokenPair> samples,
                                                      std::mt19937& prng) {
  auto weights = std::make_unique<nn::NetworkWeights>();
  weights->metadata.normalization_id = nn::kFixedScaleNormalization;
  weights->metadata.input_scale_per_m = nn::kDefaultInputScalePerM;
  for (std::size_t layer = 0; layer < nn::kLayers.size(); ++layer) {
    const nn::LayerView view = nn::Layer(*weights, layer);
    const double bound = 1.0 / std::sqrt(static_cast<double>(nn::kLayers[layer].inputs));
    std::uniform_real_distribution<float> uniform(static_cast<float>(-bound),
                                                  static_cast<float>(bound));
    for (float& w : view.weight) w = uniform(prng);
    for (float& b : view.bias) b = uniform(prng);
  }
  nn::CalibrateActivationScales(samples, weights.get());
  return weights;
}

std::vector<BudgetRow> MeasureInference(const nn::NetworkWeights& weights,
                                        std::span<const nn::TokenPair> inputs,
                                        std::int64_t clock_overhead, std::string* error) {
  std::vector<BudgetRow> rows;
  const nn::FloatEngine optimized(weights, nn::KernelKind::kOptimized);
  const nn::FloatEngine reference(weights, nn::KernelKind::kReference);
  auto quantized = nn::QuantizeNetwork(weights);
  if (!quantized.ok()) {
    *error = "cannot quantise the weights: " + quantized.error().message;
    return rows;
  }
  const nn::FixedEngine fixed(*quantized.value(), nn::KernelKind::kOptimized);

  rows.push_back(
      Measure("DOA inference, float (Infer: 2 tokens)", inputs, clock_overhead, kInferenceTarget,
              std::string(nn::KernelName(optimized.kernel())),
              [&](const nn::TokenPair& p) { return optimized.Infer(p.current, p.previous); }));
  rows.push_back(Measure(
      "DOA inference, fixed point (Infer: 2 tokens)", inputs, clock_overhead, kInferenceTarget,
      std::string(nn::KernelName(fixed.kernel())), [&](const nn::TokenPair& p) {
        return static_cast<float>(fixed.InferQ15(p.current, p.previous)) / 32768.0F;
      }));
  // Per filter update the previous token's features are cached: one Encode + one Decide.
  nn::FloatTokenFeatures float_previous;
  nn::FloatTokenFeatures float_current;
  optimized.Encode(inputs.front().previous, &float_previous);
  rows.push_back(Measure("DOA per update, float (Encode + Decide)", inputs, clock_overhead,
                         kInferenceTarget, "previous token cached", [&](const nn::TokenPair& p) {
                           optimized.Encode(p.current, &float_current);
                           const float a = optimized.Decide(float_current, float_previous);
                           float_previous = float_current;
                           return a;
                         }));
  nn::FixedTokenFeatures fixed_previous;
  nn::FixedTokenFeatures fixed_current;
  fixed.Encode(inputs.front().previous, &fixed_previous);
  rows.push_back(Measure("DOA per update, fixed point (Encode + Decide)", inputs, clock_overhead,
                         kInferenceTarget, "previous token cached", [&](const nn::TokenPair& p) {
                           fixed.Encode(p.current, &fixed_current);
                           const float a = fixed.Decide(fixed_current, fixed_previous);
                           fixed_previous = fixed_current;
                           return a;
                         }));
  rows.push_back(Measure("DOA inference, float reference kernels (Infer)", inputs, clock_overhead,
                         0, "plain loops, for comparison", [&](const nn::TokenPair& p) {
                           return reference.Infer(p.current, p.previous);
                         }));
  return rows;
}

}  // namespace doa::board
