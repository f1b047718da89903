// The DOA network as a libtorch module (training side): the same layers as nn/doa_network.h, so
// the golden generator and the PPO trainer (nn/train) share one definition, and weights move
// between torch and the engines through NetworkWeights / the .doaw file.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "nn/engine/network_weights.h"

namespace doa::nn {

struct DoaNetOutput {
  torch::Tensor a;      // [batch] degeneracy factor, sigmoid(logit)
  torch::Tensor logit;  // [batch] pre-sigmoid policy output (the trainer's action distribution)
  torch::Tensor value;  // [batch] critic value of the current token (training only)
};

class DoaNetImpl : public torch::nn::Module {
 public:
  // torch's default nn::Linear initialisation (seed with torch::manual_seed first); the pair
  // layer is initialised like a Linear with 2 inputs.
  DoaNetImpl();

  // tokens: [batch, 2, 120] (float or double), token 0 the previous update, token 1 the current.
  DoaNetOutput forward(const torch::Tensor& tokens);

  // Parameter groups for transfer learning (paper Fig. 5: freeze the backbone, fine-tune the
  // rest): pair + fc1 + fc2, and the neck (neck1, neck2).
  std::vector<torch::Tensor> BackboneParameters();
  std::vector<torch::Tensor> NeckParameters();
  std::vector<torch::Tensor> PolicyHeadParameters();  // attention + pol1 + pol2
  std::vector<torch::Tensor> CriticHeadParameters();  // critic1..4

  torch::Tensor pair_weight;  // [60, 2]: point j's own (x, y) weights
  torch::Tensor pair_bias;    // [60]
  torch::nn::Linear fc1{nullptr}, fc2{nullptr}, neck1{nullptr}, neck2{nullptr};
  torch::nn::Linear query{nullptr}, key{nullptr}, value{nullptr}, attention_out{nullptr};
  torch::nn::Linear pol1{nullptr}, pol2{nullptr};
  torch::nn::Linear critic1{nullptr}, critic2{nullptr}, critic3{nullptr}, critic4{nullptr};
};
TORCH_MODULE(DoaNet);

// The module's parameters in kLayers order (weight, bias per layer), as float tensors.
std::vector<torch::Tensor> LayerParameters(DoaNetImpl& net);

// Copies the parameters out (metadata is left default: the caller sets normalisation and
// calibration) and in. Shapes are fixed by the architecture.
NetworkWeights ToNetworkWeights(DoaNetImpl& net);
void LoadNetworkWeights(const NetworkWeights& weights, DoaNetImpl& net);

}  // namespace doa::nn
