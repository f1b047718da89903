#include "nn/engine/network_weights.h"

namespace doa::nn {
namespace {

// The field order of NetworkWeights must follow kLayers.
template <int kIn, int kOut>
constexpr bool Matches(std::size_t layer) {
  return kLayers[layer].inputs == kIn && kLayers[layer].outputs == kOut;
}
static_assert(Matches<2, kPoints>(0) && Matches<kPoints, kFc1>(1) && Matches<kFc1, kFc2>(2) &&
              Matches<kFc2, kNeck1>(3) && Matches<kNeck1, kNeck2>(4) &&
              Matches<kNeck2, kAttention>(5) && Matches<kNeck2, kAttention>(6) &&
              Matches<kNeck2, kAttention>(7) && Matches<kAttention, kAttentionOut>(8) &&
              Matches<kAttentionOut, kPolicyHidden>(9) && Matches<kPolicyHidden, 1>(10) &&
              Matches<kFc2, kCritic1>(11) && Matches<kCritic1, kCritic2>(12) &&
              Matches<kCritic2, kCritic3>(13) && Matches<kCritic3, 1>(14));

template <class View, class W>
View LayerOf(W& w, std::size_t layer) {
  switch (layer) {
    case 0:
      return {w.pair.weight, w.pair.bias};
    case 1:
      return {w.fc1.weight, w.fc1.bias};
    case 2:
      return {w.fc2.weight, w.fc2.bias};
    case 3:
      return {w.neck1.weight, w.neck1.bias};
    case 4:
      return {w.neck2.weight, w.neck2.bias};
    case 5:
      return {w.query.weight, w.query.bias};
    case 6:
      return {w.key.weight, w.key.bias};
    case 7:
      return {w.value.weight, w.value.bias};
    case 8:
      return {w.attention_out.weight, w.attention_out.bias};
    case 9:
      return {w.pol1.weight, w.pol1.bias};
    case 10:
      return {w.pol2.weight, w.pol2.bias};
    case 11:
      return {w.critic1.weight, w.critic1.bias};
    case 12:
      return {w.critic2.weight, w.critic2.bias};
    case 13:
      return {w.critic3.weight, w.critic3.bias};
    case 14:
      return {w.critic4.weight, w.critic4.bias};
    default:
      return {};
  }
}

}  // namespace

LayerView Layer(NetworkWeights& weights, std::size_t layer) {
  return LayerOf<LayerView>(weights, layer);
}

ConstLayerView Layer(const NetworkWeights& weights, std::size_t layer) {
  return LayerOf<ConstLayerView>(weights, layer);
}

}  // namespace doa::nn
