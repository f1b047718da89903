#include "nn/engine/float_reference.h"

#include <algorithm>
#include <cmath>

#include "nn/engine/internal/float_kernels.h"

namespace doa::nn {
namespace {

template <bool kRelu, int kIn, int kOut>
void Apply(const LinearWeights<kIn, kOut>& layer, const float* x, float* y) {
  internal::LinearReference<kIn, kOut, kRelu>(layer.weight.data(), layer.bias.data(), x, y);
}

}  // namespace

void ReferenceEncode(const NetworkWeights& w, const TokenInput& token, TokenTrace* t) {
  // Pair layer: each point's (x, y) through its own two weights (the paper's matrix M).
  for (std::size_t j = 0; j < kPoints; ++j) {
    const float v = w.pair.weight[2 * j] * token.values[2 * j] +
                    w.pair.weight[2 * j + 1] * token.values[2 * j + 1] + w.pair.bias[j];
    t->pair[j] = std::max(v, 0.0F);
  }
  Apply<true>(w.fc1, t->pair.data(), t->fc1.data());
  Apply<true>(w.fc2, t->fc1.data(), t->fc2.data());
  Apply<true>(w.neck1, t->fc2.data(), t->neck1.data());
  Apply<true>(w.neck2, t->neck1.data(), t->neck2.data());
  Apply<false>(w.query, t->neck2.data(), t->query.data());
  Apply<false>(w.key, t->neck2.data(), t->key.data());
  Apply<false>(w.value, t->neck2.data(), t->value.data());
}

void AttendOverTwoTokens(const float* query, const float* key_current, const float* value_current,
                         const float* key_previous, const float* value_previous, float* context,
                         float* weight_current) noexcept {
  constexpr float kInvSqrtHeadDim = 0.125F;  // 1/sqrt(64)
  for (int h = 0; h < kHeads; ++h) {
    const int base = h * kHeadDim;
    float score_current = 0.0F;
    float score_previous = 0.0F;
    for (int d = 0; d < kHeadDim; ++d) {
      score_current += query[base + d] * key_current[base + d];
      score_previous += query[base + d] * key_previous[base + d];
    }
    score_current *= kInvSqrtHeadDim;
    score_previous *= kInvSqrtHeadDim;
    // Softmax over the two keys, shifted by the maximum as torch does.
    const float top = std::max(score_current, score_previous);
    const float e_current = std::exp(score_current - top);
    const float e_previous = std::exp(score_previous - top);
    const float sum = e_current + e_previous;
    const float p_current = e_current / sum;
    const float p_previous = e_previous / sum;
    for (int d = 0; d < kHeadDim; ++d) {
      context[base + d] =
          p_current * value_current[base + d] + p_previous * value_previous[base + d];
    }
    weight_current[h] = p_current;
  }
}

void ReferenceDecide(const NetworkWeights& w, const TokenTrace& current, const TokenTrace& previous,
                     DecisionTrace* t) {
  AttendOverTwoTokens(current.query.data(), current.key.data(), current.value.data(),
                      previous.key.data(), previous.value.data(), t->context.data(),
                      t->attention_current.data());
  Apply<false>(w.attention_out, t->context.data(), t->attention_out.data());
  Apply<true>(w.pol1, t->attention_out.data(), t->pol1.data());
  Apply<false>(w.pol2, t->pol1.data(), &t->logit);
  t->a = Sigmoid(t->logit);
}

float ReferenceCritic(const NetworkWeights& w, const TokenTrace& current) {
  std::array<float, kCritic1> h1{};
  std::array<float, kCritic2> h2{};
  std::array<float, kCritic3> h3{};
  float value = 0.0F;
  Apply<true>(w.critic1, current.fc2.data(), h1.data());
  Apply<true>(w.critic2, h1.data(), h2.data());
  Apply<true>(w.critic3, h2.data(), h3.data());
  Apply<false>(w.critic4, h3.data(), &value);
  return value;
}

}  // namespace doa::nn
