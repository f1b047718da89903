#include "nn/engine/calibrate.h"

#include <algorithm>
#include <cmath>

#include "nn/engine/float_reference.h"

namespace doa::nn {
namespace {

template <class Container>
void TrackMax(const Container& values, float* max_abs) {
  for (const float v : values) *max_abs = std::max(*max_abs, std::fabs(v));
}

}  // namespace

void TrackActivationMaxAbs(const NetworkWeights& weights, const TokenPair& sample,
                           std::array<float, kActivationCount>* max_abs) {
  const auto slot = [&](Activation a) { return &(*max_abs)[static_cast<std::size_t>(a)]; };
  TokenTrace current;
  TokenTrace previous;
  DecisionTrace decision;
  ReferenceEncode(weights, sample.current, &current);
  ReferenceEncode(weights, sample.previous, &previous);
  ReferenceDecide(weights, current, previous, &decision);
  for (const TokenTrace* t : {&current, &previous}) {
    TrackMax(t->pair, slot(Activation::kPairOut));
    TrackMax(t->fc1, slot(Activation::kFc1Out));
    TrackMax(t->fc2, slot(Activation::kFc2Out));
    TrackMax(t->neck1, slot(Activation::kNeck1Out));
    TrackMax(t->neck2, slot(Activation::kNeck2Out));
    TrackMax(t->query, slot(Activation::kQueryOut));
    TrackMax(t->key, slot(Activation::kKeyOut));
    TrackMax(t->value, slot(Activation::kValueOut));
  }
  TrackMax(sample.current.values, slot(Activation::kInputs));
  TrackMax(sample.previous.values, slot(Activation::kInputs));
  TrackMax(decision.attention_out, slot(Activation::kAttentionOutput));
  TrackMax(decision.pol1, slot(Activation::kPolicyHiddenOut));
}

void CalibrateActivationScales(std::span<const TokenPair> samples, NetworkWeights* weights,
                               float headroom) {
  std::array<float, kActivationCount> max_abs{};
  for (const TokenPair& sample : samples) TrackActivationMaxAbs(*weights, sample, &max_abs);
  for (std::size_t i = 0; i < max_abs.size(); ++i) {
    const float range = max_abs[i] > 0.0F ? max_abs[i] * headroom : 1.0F;
    weights->metadata.activation_scales[i] = range / 32767.0F;
  }
}

}  // namespace doa::nn
