#include "nn/engine/quantize.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <span>
#include <string>

namespace doa::nn {
namespace {

constexpr double kInt16Max = 32767.0;
constexpr std::int64_t kAccumulatorMax = 2147483647;  // int32

float ScaleOf(const NetworkMetadata& m, Activation a) {
  return m.activation_scales[static_cast<std::size_t>(a)];
}

// The channel's weight scale, quantize.h: the int16 range or the accumulator bound, whichever
// is coarser.
double WeightScale(std::span<const float> row, float bias, double input_scale) {
  double max_abs = 0.0;
  double sum_abs = 0.0;
  for (const float w : row) {
    const double magnitude = std::fabs(static_cast<double>(w));
    max_abs = std::max(max_abs, magnitude);
    sum_abs += magnitude;
  }
  const double rounding_margin = 0.5 + kInt16Max * static_cast<double>(row.size()) / 2.0;
  const double accumulator_bound =
      std::fabs(static_cast<double>(bias)) / input_scale + kInt16Max * sum_abs;
  const double scale =
      std::max(max_abs / kInt16Max,
               accumulator_bound / (static_cast<double>(kAccumulatorMax) - rounding_margin));
  return scale > 0.0 ? scale : 1.0;
}

template <int kIn, int kOut>
Status QuantizeLayer(const char* name, const LinearWeights<kIn, kOut>& src, float input_scale,
                     double output_scale, QuantLinear<kIn, kOut>* dst,
                     int input_fraction_bits = 0) {
  const auto s_in = static_cast<double>(input_scale);
  for (int o = 0; o < kOut; ++o) {
    const auto row = static_cast<std::size_t>(o) * kIn;
    const auto channel = static_cast<std::size_t>(o);
    const std::span<const float> weights(src.weight.data() + row, kIn);
    const double weight_scale = WeightScale(weights, src.bias[channel], s_in);
    std::int64_t bound = 0;  // |q_b| + 32767 · Σ|q_w|: the largest |accumulator|
    for (int i = 0; i < kIn; ++i) {
      const auto at = row + static_cast<std::size_t>(i);
      const double q = std::clamp(std::round(static_cast<double>(src.weight[at]) / weight_scale),
                                  -kInt16Max, kInt16Max);
      dst->weight[at] = static_cast<std::int16_t>(q);
      bound += std::abs(std::int64_t{dst->weight[at]}) * 32767;
    }
    const double accumulator_scale = s_in * weight_scale;
    const double bias = std::round(static_cast<double>(src.bias[channel]) / accumulator_scale);
    if (!(std::fabs(bias) <= static_cast<double>(kAccumulatorMax)) ||
        bound + static_cast<std::int64_t>(std::fabs(bias)) > kAccumulatorMax) {
      return Error{std::string("quantize: ") + name + " channel " + std::to_string(o) +
                   ": its bias and weights can overflow the int32 accumulator at input scale " +
                   std::to_string(input_scale) + ": recalibrate"};
    }
    dst->bias[channel] = static_cast<std::int32_t>(bias);
    // The accumulator is at s_in · 2^-bits · s_w when the input is that much finer (the pair
    // layer: its bias is shifted up by `bits` when summed, fixed_engine.cc).
    const double multiplier = std::ldexp(accumulator_scale, -input_fraction_bits) / output_scale;
    if (!QuantizeMultiplier(multiplier, &dst->multiplier[channel])) {
      return Error{std::string("quantize: ") + name + " channel " + std::to_string(o) +
                   " has a rescale factor outside [2^-69, 2^30]"};
    }
  }
  return Status::Ok();
}

}  // namespace

Result<std::unique_ptr<QuantNetwork>> QuantizeNetwork(const NetworkWeights& w) {
  const NetworkMetadata& m = w.metadata;
  if (!IsCalibrated(m)) {
    return Error{"quantize: the weights have no activation scales (calibrate before quantising)"};
  }
  auto q = std::make_unique<QuantNetwork>();
  // The power of two is exact: the same float on every platform.
  q->input_inverse_scale = std::ldexp(1.0F / ScaleOf(m, Activation::kInputs), kInputFractionBits);
  const auto s = [&](Activation a) { return ScaleOf(m, a); };
  const auto d = [&](Activation a) { return static_cast<double>(ScaleOf(m, a)); };
  const double logit_scale = std::ldexp(1.0, -kLogitFractionBits);
  Status status;
  const auto run = [&](Status next) {
    if (status && !next) status = next;
  };
  run(QuantizeLayer("pair", w.pair, s(Activation::kInputs), d(Activation::kPairOut), &q->pair,
                    kInputFractionBits));
  run(QuantizeLayer("fc1", w.fc1, s(Activation::kPairOut), d(Activation::kFc1Out), &q->fc1));
  run(QuantizeLayer("fc2", w.fc2, s(Activation::kFc1Out), d(Activation::kFc2Out), &q->fc2));
  run(QuantizeLayer("neck1", w.neck1, s(Activation::kFc2Out), d(Activation::kNeck1Out), &q->neck1));
  run(QuantizeLayer("neck2", w.neck2, s(Activation::kNeck1Out), d(Activation::kNeck2Out),
                    &q->neck2));
  run(QuantizeLayer("attn.q", w.query, s(Activation::kNeck2Out), d(Activation::kQueryOut),
                    &q->query));
  run(QuantizeLayer("attn.k", w.key, s(Activation::kNeck2Out), d(Activation::kKeyOut), &q->key));
  run(QuantizeLayer("attn.v", w.value, s(Activation::kNeck2Out), d(Activation::kValueOut),
                    &q->value));
  run(QuantizeLayer("attn.out", w.attention_out, s(Activation::kValueOut),
                    d(Activation::kAttentionOutput), &q->attention_out));
  run(QuantizeLayer("pol1", w.pol1, s(Activation::kAttentionOutput),
                    d(Activation::kPolicyHiddenOut), &q->pol1));
  run(QuantizeLayer("pol2", w.pol2, s(Activation::kPolicyHiddenOut), logit_scale, &q->pol2));
  if (!status) return status.error();
  // Scaled dot-product attention, 1/sqrt(64) = 1/8, into Q12.
  const double score = d(Activation::kQueryOut) * d(Activation::kKeyOut) * 0.125 / logit_scale;
  if (!QuantizeMultiplier(score, &q->score)) {
    return Error{"quantize: the attention score rescale factor is outside [2^-69, 2^30]"};
  }
  if (!QuantizeMultiplier(std::ldexp(1.0, -15), &q->context)) {
    return Error{"quantize: internal error, the context multiplier 2^-15"};
  }
  return q;
}

}  // namespace doa::nn
