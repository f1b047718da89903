#include "nn/torch_model/doa_torch_model.h"

#include <cmath>
#include <cstring>

namespace doa::nn {
namespace {

torch::nn::Linear MakeLinear(DoaNetImpl* self, const char* name, int inputs, int outputs) {
  return self->register_module(name, torch::nn::Linear(inputs, outputs));
}

void Append(std::vector<torch::Tensor>* out, const torch::nn::Linear& layer) {
  out->push_back(layer->weight);
  out->push_back(layer->bias);
}

}  // namespace

DoaNetImpl::DoaNetImpl() {
  // nn.Linear's default for fan_in = 2: U(−1/√2, 1/√2) for weights and biases.
  const double bound = 1.0 / std::sqrt(2.0);
  pair_weight =
      register_parameter("pair_weight", torch::empty({kPoints, 2}).uniform_(-bound, bound));
  pair_bias = register_parameter("pair_bias", torch::empty({kPoints}).uniform_(-bound, bound));
  fc1 = MakeLinear(this, "fc1", kPoints, kFc1);
  fc2 = MakeLinear(this, "fc2", kFc1, kFc2);
  neck1 = MakeLinear(this, "neck1", kFc2, kNeck1);
  neck2 = MakeLinear(this, "neck2", kNeck1, kNeck2);
  query = MakeLinear(this, "query", kNeck2, kAttention);
  key = MakeLinear(this, "key", kNeck2, kAttention);
  value = MakeLinear(this, "value", kNeck2, kAttention);
  attention_out = MakeLinear(this, "attention_out", kAttention, kAttentionOut);
  pol1 = MakeLinear(this, "pol1", kAttentionOut, kPolicyHidden);
  pol2 = MakeLinear(this, "pol2", kPolicyHidden, 1);
  critic1 = MakeLinear(this, "critic1", kFc2, kCritic1);
  critic2 = MakeLinear(this, "critic2", kCritic1, kCritic2);
  critic3 = MakeLinear(this, "critic3", kCritic2, kCritic3);
  critic4 = MakeLinear(this, "critic4", kCritic3, 1);
}

DoaNetOutput DoaNetImpl::forward(const torch::Tensor& tokens) {
  const std::int64_t batch = tokens.size(0);
  const torch::Tensor points = tokens.reshape({batch, kTokens, kPoints, 2});
  // Pair layer (the paper's matrix M): each point's (x, y) through its own two weights.
  torch::Tensor h = torch::relu((points * pair_weight).sum(-1) + pair_bias);
  h = torch::relu(fc1(h));
  const torch::Tensor backbone = torch::relu(fc2(h));  // [batch, 2, 256]
  torch::Tensor n = torch::relu(neck1(backbone));
  n = torch::relu(neck2(n));
  // Multi-head attention over the two tokens: 3 heads of 64, scaled dot product.
  auto heads = [&](const torch::Tensor& t) {
    return t.reshape({batch, kTokens, kHeads, kHeadDim}).transpose(1, 2);  // [b, 3, 2, 64]
  };
  const torch::Tensor q = heads(query(n));
  const torch::Tensor k = heads(key(n));
  const torch::Tensor v = heads(value(n));
  const torch::Tensor scores = torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(double{kHeadDim});
  const torch::Tensor context = torch::matmul(torch::softmax(scores, -1), v)
                                    .transpose(1, 2)
                                    .reshape({batch, kTokens, kAttention});
  const torch::Tensor attended = attention_out(context);  // [batch, 2, 64]
  const torch::Tensor current = attended.select(1, kTokens - 1);
  DoaNetOutput out;
  out.logit = pol2(torch::relu(pol1(current))).squeeze(-1);
  out.a = torch::sigmoid(out.logit);
  const torch::Tensor c = backbone.select(1, kTokens - 1);
  out.value =
      critic4(torch::relu(critic3(torch::relu(critic2(torch::relu(critic1(c))))))).squeeze(-1);
  return out;
}

std::vector<torch::Tensor> DoaNetImpl::BackboneParameters() {
  std::vector<torch::Tensor> p = {pair_weight, pair_bias};
  Append(&p, fc1);
  Append(&p, fc2);
  return p;
}

std::vector<torch::Tensor> DoaNetImpl::NeckParameters() {
  std::vector<torch::Tensor> p;
  Append(&p, neck1);
  Append(&p, neck2);
  return p;
}

std::vector<torch::Tensor> DoaNetImpl::PolicyHeadParameters() {
  std::vector<torch::Tensor> p;
  for (const auto* l : {&query, &key, &value, &attention_out, &pol1, &pol2}) Append(&p, *l);
  return p;
}

std::vector<torch::Tensor> DoaNetImpl::CriticHeadParameters() {
  std::vector<torch::Tensor> p;
  for (const auto* l : {&critic1, &critic2, &critic3, &critic4}) Append(&p, *l);
  return p;
}

std::vector<torch::Tensor> LayerParameters(DoaNetImpl& net) {
  // Same order as kLayers.
  std::vector<torch::Tensor> p = {net.pair_weight, net.pair_bias};
  for (const auto* l : {&net.fc1, &net.fc2, &net.neck1, &net.neck2, &net.query, &net.key,
                        &net.value, &net.attention_out, &net.pol1, &net.pol2, &net.critic1,
                        &net.critic2, &net.critic3, &net.critic4}) {
    Append(&p, *l);
  }
  return p;
}

NetworkWeights ToNetworkWeights(DoaNetImpl& net) {
  NetworkWeights weights;
  const std::vector<torch::Tensor> params = LayerParameters(net);
  for (std::size_t l = 0; l < kLayers.size(); ++l) {
    const LayerView view = Layer(weights, l);
    for (const auto& [tensor, dst] :
         {std::pair{params[2 * l], view.weight}, std::pair{params[2 * l + 1], view.bias}}) {
      const torch::Tensor t = tensor.detach().to(torch::kCPU, torch::kFloat).contiguous();
      TORCH_CHECK(static_cast<std::size_t>(t.numel()) == dst.size(), "layer size mismatch");
      std::memcpy(dst.data(), t.data_ptr<float>(), dst.size() * sizeof(float));
    }
  }
  return weights;
}

void LoadNetworkWeights(const NetworkWeights& weights, DoaNetImpl& net) {
  torch::NoGradGuard no_grad;
  const std::vector<torch::Tensor> params = LayerParameters(net);
  for (std::size_t l = 0; l < kLayers.size(); ++l) {
    const ConstLayerView view = Layer(weights, l);
    for (const auto& [tensor, src] :
         {std::pair{params[2 * l], view.weight}, std::pair{params[2 * l + 1], view.bias}}) {
      TORCH_CHECK(static_cast<std::size_t>(tensor.numel()) == src.size(), "layer size mismatch");
      // from_blob wants a mutable pointer; the tensor only serves as the source of copy_.
      const torch::Tensor from =
          torch::from_blob(const_cast<float*>(src.data()), tensor.sizes(), torch::kFloat);
      tensor.copy_(from);
    }
  }
}

}  // namespace doa::nn
