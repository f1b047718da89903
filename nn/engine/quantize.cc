#include "nn/engine/quantize.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace doa::nn {
namespace {

constexpr double kMaxBias = 1073741824.0;  // 2^30, see the overflow bound in quantize.h

float ScaleOf(const NetworkMetadata& m, Activation a) {
  return m.activation_scales[static_cast<std::size_t>(a)];
}

template <int kIn, int kOut>
Status QuantizeLayer(const char* name, const LinearWeights<kIn, kOut>& src, float input_scale,
                     double output_scale, QuantLinear<kIn, kOut>* dst) {
  for (int o = 0; o < kOut; ++o) {
    const auto row = static_cast<std::size_t>(o) * kIn;
    float max_abs = 0.0F;
    for (int i = 0; i < kIn; ++i)
      max_abs = std::max(max_abs, std::fabs(src.weight[row + static_cast<std::size_t>(i)]));
    const float weight_scale = max_abs > 0.0F ? max_abs / 127.0F : 1.0F;
    for (int i = 0; i < kIn; ++i) {
      const auto at = row + static_cast<std::size_t>(i);
      const float q = std::round(src.weight[at] / weight_scale);
      dst->weight[at] = static_cast<std::int8_t>(std::clamp(q, -127.0F, 127.0F));
    }
    const double accumulator_scale =
        static_cast<double>(input_scale) * static_cast<double>(weight_scale);
    const double bias =
        std::round(static_cast<double>(src.bias[static_cast<std::size_t>(o)]) / accumulator_scale);
    if (!(std::fabs(bias) <= kMaxBias)) {
      return Error{std::string("quantize: ") + name + ".bias[" + std::to_string(o) +
                   "] is too large for the input scale (|q| > 2^30): recalibrate"};
    }
    dst->bias[static_cast<std::size_t>(o)] = static_cast<std::int32_t>(bias);
    if (!QuantizeMultiplier(accumulator_scale / output_scale,
                            &dst->multiplier[static_cast<std::size_t>(o)])) {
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
  q->input_inverse_scale = 1.0F / ScaleOf(m, Activation::kInputs);
  const auto s = [&](Activation a) { return ScaleOf(m, a); };
  const auto d = [&](Activation a) { return static_cast<double>(ScaleOf(m, a)); };
  const double logit_scale = std::ldexp(1.0, -kLogitFractionBits);
  Status status;
  const auto run = [&](Status next) {
    if (status && !next) status = next;
  };
  run(QuantizeLayer("pair", w.pair, s(Activation::kInputs), d(Activation::kPairOut), &q->pair));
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
