#include "nn/engine/float_engine.h"

#include <algorithm>

#include "nn/engine/float_reference.h"
#include "nn/engine/internal/float_kernels.h"

namespace doa::nn {

using internal::PackTransposed;

// Inference layers only. For kReference the matrices stay in torch's [out][in] layout; for
// kOptimized they are packed [in][out] (internal/float_kernels.h).
struct FloatEngine::Packed {
  template <int kIn, int kOut>
  struct Layer {
    alignas(64) std::array<float, static_cast<std::size_t>(kIn* kOut)> weight{};
    alignas(64) std::array<float, static_cast<std::size_t>(kOut)> bias{};
  };
  Layer<2, kPoints> pair;  // never packed: each point has its own two weights
  Layer<kPoints, kFc1> fc1;
  Layer<kFc1, kFc2> fc2;
  Layer<kFc2, kNeck1> neck1;
  Layer<kNeck1, kNeck2> neck2;
  Layer<kNeck2, kAttention> query;
  Layer<kNeck2, kAttention> key;
  Layer<kNeck2, kAttention> value;
  Layer<kAttention, kAttentionOut> attention_out;
  Layer<kAttentionOut, kPolicyHidden> pol1;
  Layer<kPolicyHidden, 1> pol2;  // a single dot product: kept as is
};

namespace {

template <int kIn, int kOut, class Dst>
void CopyLayer(const LinearWeights<kIn, kOut>& src, bool pack, Dst* dst) {
  if (pack) {
    PackTransposed(src.weight.data(), kIn, kOut, dst->weight.data());
  } else {
    dst->weight = src.weight;
  }
  dst->bias = src.bias;
}

template <bool kRelu, KernelKind kKind, class L>
void Run(const L& layer, const float* x, float* y) noexcept {
  constexpr int kIn = static_cast<int>(std::tuple_size_v<decltype(layer.weight)>) /
                      static_cast<int>(std::tuple_size_v<decltype(layer.bias)>);
  constexpr int kOut = static_cast<int>(std::tuple_size_v<decltype(layer.bias)>);
  if constexpr (kKind == KernelKind::kReference) {
    internal::LinearReference<kIn, kOut, kRelu>(layer.weight.data(), layer.bias.data(), x, y);
  } else {
#if defined(__ARM_NEON)
    internal::LinearNeon<kIn, kOut, kRelu>(layer.weight.data(), layer.bias.data(), x, y);
#else
    internal::LinearBlocked<kIn, kOut, kRelu>(layer.weight.data(), layer.bias.data(), x, y);
#endif
  }
}

template <KernelKind kKind, class P>
void EncodeWith(const P& p, const TokenInput& token, FloatTokenFeatures* f) noexcept {
  alignas(64) std::array<float, kPoints> pair;
  alignas(64) std::array<float, kFc1> fc1;
  alignas(64) std::array<float, kFc2> fc2;
  alignas(64) std::array<float, kNeck1> neck1;
  alignas(64) std::array<float, kNeck2> neck2;
  for (std::size_t j = 0; j < kPoints; ++j) {
    const float v = p.pair.weight[2 * j] * token.values[2 * j] +
                    p.pair.weight[2 * j + 1] * token.values[2 * j + 1] + p.pair.bias[j];
    pair[j] = std::max(v, 0.0F);
  }
  Run<true, kKind>(p.fc1, pair.data(), fc1.data());
  Run<true, kKind>(p.fc2, fc1.data(), fc2.data());
  Run<true, kKind>(p.neck1, fc2.data(), neck1.data());
  Run<true, kKind>(p.neck2, neck1.data(), neck2.data());
  Run<false, kKind>(p.query, neck2.data(), f->query.data());
  Run<false, kKind>(p.key, neck2.data(), f->key.data());
  Run<false, kKind>(p.value, neck2.data(), f->value.data());
}

template <KernelKind kKind, class P>
float DecideWith(const P& p, const FloatTokenFeatures& current,
                 const FloatTokenFeatures& previous) noexcept {
  alignas(64) std::array<float, kAttention> context;
  alignas(64) std::array<float, kAttentionOut> attended;
  alignas(64) std::array<float, kPolicyHidden> hidden;
  std::array<float, kHeads> weight_current;
  AttendOverTwoTokens(current.query.data(), current.key.data(), current.value.data(),
                      previous.key.data(), previous.value.data(), context.data(),
                      weight_current.data());
  Run<false, kKind>(p.attention_out, context.data(), attended.data());
  Run<true, kKind>(p.pol1, attended.data(), hidden.data());
  float logit = p.pol2.bias[0];
  for (std::size_t i = 0; i < kPolicyHidden; ++i) logit += p.pol2.weight[i] * hidden[i];
  return Sigmoid(logit);
}

}  // namespace

std::string_view KernelName(KernelKind kind) {
  if (kind == KernelKind::kReference) return "reference";
#if defined(__ARM_NEON)
  return "neon";
#else
  return "blocked";
#endif
}

FloatEngine::FloatEngine(const NetworkWeights& w, KernelKind kernel)
    : kernel_(kernel), metadata_(w.metadata), packed_(std::make_unique<Packed>()) {
  const bool pack = kernel == KernelKind::kOptimized;
  Packed& p = *packed_;
  CopyLayer(w.pair, false, &p.pair);
  CopyLayer(w.fc1, pack, &p.fc1);
  CopyLayer(w.fc2, pack, &p.fc2);
  CopyLayer(w.neck1, pack, &p.neck1);
  CopyLayer(w.neck2, pack, &p.neck2);
  CopyLayer(w.query, pack, &p.query);
  CopyLayer(w.key, pack, &p.key);
  CopyLayer(w.value, pack, &p.value);
  CopyLayer(w.attention_out, pack, &p.attention_out);
  CopyLayer(w.pol1, pack, &p.pol1);
  CopyLayer(w.pol2, false, &p.pol2);
}

FloatEngine::~FloatEngine() = default;

void FloatEngine::Encode(const TokenInput& token, FloatTokenFeatures* features) const noexcept {
  if (kernel_ == KernelKind::kReference) {
    EncodeWith<KernelKind::kReference>(*packed_, token, features);
  } else {
    EncodeWith<KernelKind::kOptimized>(*packed_, token, features);
  }
}

float FloatEngine::Decide(const FloatTokenFeatures& current,
                          const FloatTokenFeatures& previous) const noexcept {
  if (kernel_ == KernelKind::kReference) {
    return DecideWith<KernelKind::kReference>(*packed_, current, previous);
  }
  return DecideWith<KernelKind::kOptimized>(*packed_, current, previous);
}

float FloatEngine::Infer(const TokenInput& current, const TokenInput& previous) const noexcept {
  FloatTokenFeatures current_features;
  FloatTokenFeatures previous_features;
  Encode(previous, &previous_features);
  Encode(current, &current_features);
  return Decide(current_features, previous_features);
}

}  // namespace doa::nn
