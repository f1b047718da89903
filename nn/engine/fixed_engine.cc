#include "nn/engine/fixed_engine.h"

#include <cmath>

#include "nn/engine/internal/fixed_kernels.h"

namespace doa::nn {
namespace {

template <int kIn, int kOut>
void PackLayer(QuantLinear<kIn, kOut>* layer) {
  const auto original = layer->weight;
  internal::PackTransposedInt(original.data(), kIn, kOut, layer->weight.data());
}

template <bool kRelu, KernelKind kKind, int kIn, int kOut>
void Run(const QuantLinear<kIn, kOut>& l, const std::int16_t* x, std::int16_t* y) noexcept {
  if constexpr (kKind == KernelKind::kReference) {
    internal::QLinearReference<kIn, kOut, kRelu>(l.weight.data(), l.bias.data(),
                                                 l.multiplier.data(), x, y);
  } else {
#if defined(__ARM_NEON)
    internal::QLinearNeon<kIn, kOut, kRelu>(l.weight.data(), l.bias.data(), l.multiplier.data(), x,
                                            y);
#else
    internal::QLinearBlocked<kIn, kOut, kRelu>(l.weight.data(), l.bias.data(), l.multiplier.data(),
                                               x, y);
#endif
  }
}

template <KernelKind kKind>
void EncodeWith(const QuantNetwork& n, const TokenInput& token, FixedTokenFeatures* f) noexcept {
  alignas(64) std::array<std::int16_t, kPoints> pair;
  alignas(64) std::array<std::int16_t, kFc1> fc1;
  alignas(64) std::array<std::int16_t, kFc2> fc2;
  alignas(64) std::array<std::int16_t, kNeck1> neck1;
  alignas(64) std::array<std::int16_t, kNeck2> neck2;
  // The pair layer takes the input at s_input · 2^-kInputFractionBits (quantize.h): int32
  // inputs × int16 weights + the int32 bias shifted to that scale, summed in int64 (exact).
  for (std::size_t j = 0; j < kPoints; ++j) {
    const std::int64_t x = QuantizeInput(token.values[2 * j], n.input_inverse_scale);
    const std::int64_t y = QuantizeInput(token.values[2 * j + 1], n.input_inverse_scale);
    const std::int64_t acc = n.pair.weight[2 * j] * x + n.pair.weight[2 * j + 1] * y +
                             std::int64_t{n.pair.bias[j]} * (std::int64_t{1} << kInputFractionBits);
    const std::int32_t v = Requantize(acc, n.pair.multiplier[j]);
    pair[j] = SaturateToInt16(v < 0 ? 0 : v);
  }
  Run<true, kKind>(n.fc1, pair.data(), fc1.data());
  Run<true, kKind>(n.fc2, fc1.data(), fc2.data());
  Run<true, kKind>(n.neck1, fc2.data(), neck1.data());
  Run<true, kKind>(n.neck2, neck1.data(), neck2.data());
  Run<false, kKind>(n.query, neck2.data(), f->query.data());
  Run<false, kKind>(n.key, neck2.data(), f->key.data());
  Run<false, kKind>(n.value, neck2.data(), f->value.data());
}

template <KernelKind kKind>
std::int32_t DecideWith(const QuantNetwork& n, const FixedTokenFeatures& current,
                        const FixedTokenFeatures& previous) noexcept {
  alignas(64) std::array<std::int16_t, kAttention> context;
  alignas(64) std::array<std::int16_t, kAttentionOut> attended;
  alignas(64) std::array<std::int16_t, kPolicyHidden> hidden;
  for (std::size_t h = 0; h < kHeads; ++h) {
    const std::size_t base = h * kHeadDim;
    // 64 int16 × int16 products can exceed int32: the score sums in int64 (exact).
    std::int64_t score_difference = 0;
    for (std::size_t d = 0; d < kHeadDim; ++d) {
      const std::int32_t q = current.query[base + d];
      score_difference += static_cast<std::int64_t>(q * current.key[base + d]) -
                          static_cast<std::int64_t>(q * previous.key[base + d]);
    }
    // softmax over two scores = sigmoid of their difference: p_cur = σ(s_cur − s_prev).
    const std::int32_t p_current = SigmoidQ15(Requantize(score_difference, n.score));
    const std::int32_t p_previous = kProbabilityOne - p_current;
    for (std::size_t d = 0; d < kHeadDim; ++d) {
      const std::int64_t mix = std::int64_t{p_current} * current.value[base + d] +
                               std::int64_t{p_previous} * previous.value[base + d];
      context[base + d] = SaturateToInt16(Requantize(mix, n.context));
    }
  }
  Run<false, kKind>(n.attention_out, context.data(), attended.data());
  Run<true, kKind>(n.pol1, attended.data(), hidden.data());
  std::int32_t acc = n.pol2.bias[0];
  for (std::size_t i = 0; i < kPolicyHidden; ++i) acc += n.pol2.weight[i] * hidden[i];
  return SigmoidQ15(Requantize(acc, n.pol2.multiplier[0]));
}

}  // namespace

std::int32_t QuantizeInput(float x, float inverse_scale) noexcept {
  const float scaled = x * inverse_scale;
  if (!(scaled == scaled)) return 0;
  if (scaled >= static_cast<float>(kInputMax)) return kInputMax;
  if (scaled <= -static_cast<float>(kInputMax)) return -kInputMax;
  // kInputMax < 2^23: every integer in range is a float, so the only rounding is lround's.
  return static_cast<std::int32_t>(std::lround(scaled));
}

FixedEngine::FixedEngine(const QuantNetwork& network, KernelKind kernel)
    : kernel_(kernel), network_(std::make_unique<QuantNetwork>(network)) {
  if (kernel != KernelKind::kOptimized) return;
  QuantNetwork& n = *network_;
  PackLayer(&n.fc1);
  PackLayer(&n.fc2);
  PackLayer(&n.neck1);
  PackLayer(&n.neck2);
  PackLayer(&n.query);
  PackLayer(&n.key);
  PackLayer(&n.value);
  PackLayer(&n.attention_out);
  PackLayer(&n.pol1);
}

FixedEngine::~FixedEngine() = default;

void FixedEngine::Encode(const TokenInput& token, FixedTokenFeatures* features) const noexcept {
  if (kernel_ == KernelKind::kReference) {
    EncodeWith<KernelKind::kReference>(*network_, token, features);
  } else {
    EncodeWith<KernelKind::kOptimized>(*network_, token, features);
  }
}

std::int32_t FixedEngine::DecideQ15(const FixedTokenFeatures& current,
                                    const FixedTokenFeatures& previous) const noexcept {
  if (kernel_ == KernelKind::kReference) {
    return DecideWith<KernelKind::kReference>(*network_, current, previous);
  }
  return DecideWith<KernelKind::kOptimized>(*network_, current, previous);
}

float FixedEngine::Decide(const FixedTokenFeatures& current,
                          const FixedTokenFeatures& previous) const noexcept {
  return static_cast<float>(DecideQ15(current, previous)) / static_cast<float>(kProbabilityOne);
}

std::int32_t FixedEngine::InferQ15(const TokenInput& current,
                                   const TokenInput& previous) const noexcept {
  FixedTokenFeatures current_features;
  FixedTokenFeatures previous_features;
  Encode(previous, &previous_features);
  Encode(current, &current_features);
  return DecideQ15(current_features, previous_features);
}

}  // namespace doa::nn
