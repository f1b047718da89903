// doa-nn-parity-probe --weights FILE.doaw --states FILE: where the fixed-point engine's error on
// a comes from. On recorded states (nn/train/recorded_states.h; even states are the ones the
// export calibrates on, odd ones are held out) it prints
//   1. per activation: its scale, the largest |value| on calibration and held-out states, and
//      the share of the int16 range the held-out states use (> 1 = saturation);
//   2. max |Δa| against the float reference with ONE source of error simulated at a time: one
//      activation rounded to its int16 scale, one layer's weights as per-channel int8 (the
//      engine before issue 6) or as the engine's int16 (dequantised from QuantizeNetwork), the
//      sigmoid table; the input rounded at int16 per feature group (p_z x, p_z y, p_u x, p_u y,
//      with each group's largest |value|) and all of it at steps 2^4, 2^8, 2^12 finer (the
//      engine's input is int32 at s_input · 2^-8 since the retrain of
//      docs/experiments/2026-12-22-training-eight-seeds-long-stage2.md) — and the real fixed
//      engine, which combines them all. "activation inputs int16" is the int16 input of the engine
//      before that change.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "common/command_line.h"
#include "nn/engine/calibrate.h"
#include "nn/engine/fixed_engine.h"
#include "nn/engine/float_engine.h"
#include "nn/engine/float_reference.h"
#include "nn/engine/quantize.h"
#include "nn/train/recorded_states.h"
#include "nn/weights/network_file.h"

namespace doa::nn {
namespace {

constexpr const char* kActivationNames[kActivationCount] = {
    "inputs", "pair",   "fc1",    "fc2",      "neck1", "neck2",
    "attn.q", "attn.k", "attn.v", "attn.out", "pol1"};

// The one simulated error source of a forward pass (or none).
struct Fault {
  int activation = -1;  // Activation index rounded to its int16 scale
  bool sigmoid_table = false;
  // Input features rounded to the int16 input scale by group (feature index % 4: p_z x, p_z y,
  // p_u x, p_u y; bit g = group g), and the input step as a fraction of s_input (1 = int16).
  unsigned input_groups = 0;
  float input_step = 1.0F;
};

constexpr const char* kInputGroupNames[4] = {"p_z x", "p_z y", "p_u x", "p_u y"};

float RoundToScale(float v, float scale) {
  return std::clamp(std::round(v / scale), -32767.0F, 32767.0F) * scale;
}

template <class Values>
void MaybeRound(const NetworkWeights& w, const Fault& f, Activation a, Values* values) {
  if (f.activation != static_cast<int>(a)) return;
  const float s = w.metadata.activation_scales[static_cast<std::size_t>(a)];
  for (float& v : *values) v = RoundToScale(v, s);
}

template <int kIn, int kOut, class In, class Out>
void Linear(const LinearWeights<kIn, kOut>& l, const In& x, bool relu, Out* y) {
  for (int o = 0; o < kOut; ++o) {
    float acc = l.bias[static_cast<std::size_t>(o)];
    for (int i = 0; i < kIn; ++i) {
      acc += l.weight[static_cast<std::size_t>(o * kIn + i)] * x[static_cast<std::size_t>(i)];
    }
    (*y)[static_cast<std::size_t>(o)] = relu ? std::max(acc, 0.0F) : acc;
  }
}

float Sigmoid(double z, bool table) {
  if (!table) return static_cast<float>(1.0 / (1.0 + std::exp(-z)));
  const double q12 = std::clamp(std::round(z * 4096.0), -1e9, 1e9);
  return static_cast<float>(SigmoidQ15(static_cast<std::int32_t>(q12))) / 32768.0F;
}

struct Features {
  std::array<float, kAttention> query{}, key{}, value{};
};

Features Encode(const NetworkWeights& w, const Fault& f, TokenInput in) {
  std::array<float, kPoints> pair{};
  std::array<float, kFc1> fc1{};
  std::array<float, kFc2> fc2{};
  std::array<float, kNeck1> neck1{};
  std::array<float, kNeck2> neck2{};
  Features out;
  MaybeRound(w, f, Activation::kInputs, &in.values);
  if (f.input_groups != 0) {
    const float s =
        w.metadata.activation_scales[static_cast<std::size_t>(Activation::kInputs)] * f.input_step;
    for (std::size_t i = 0; i < in.values.size(); ++i) {
      if ((f.input_groups >> (i % 4)) & 1U) in.values[i] = std::round(in.values[i] / s) * s;
    }
  }
  for (std::size_t j = 0; j < kPoints; ++j) {
    pair[j] = std::max(0.0F, w.pair.weight[2 * j] * in.values[2 * j] +
                                 w.pair.weight[2 * j + 1] * in.values[2 * j + 1] + w.pair.bias[j]);
  }
  MaybeRound(w, f, Activation::kPairOut, &pair);
  Linear(w.fc1, pair, true, &fc1);
  MaybeRound(w, f, Activation::kFc1Out, &fc1);
  Linear(w.fc2, fc1, true, &fc2);
  MaybeRound(w, f, Activation::kFc2Out, &fc2);
  Linear(w.neck1, fc2, true, &neck1);
  MaybeRound(w, f, Activation::kNeck1Out, &neck1);
  Linear(w.neck2, neck1, true, &neck2);
  MaybeRound(w, f, Activation::kNeck2Out, &neck2);
  Linear(w.query, neck2, false, &out.query);
  MaybeRound(w, f, Activation::kQueryOut, &out.query);
  Linear(w.key, neck2, false, &out.key);
  MaybeRound(w, f, Activation::kKeyOut, &out.key);
  Linear(w.value, neck2, false, &out.value);
  MaybeRound(w, f, Activation::kValueOut, &out.value);
  return out;
}

float Decide(const NetworkWeights& w, const Fault& f, const Features& c, const Features& p) {
  std::array<float, kAttention> context{};
  std::array<float, kAttentionOut> attended{};
  std::array<float, kPolicyHidden> hidden{};
  std::array<float, 1> logit{};
  for (std::size_t h = 0; h < kHeads; ++h) {
    double difference = 0.0;  // s_cur − s_prev: softmax over two tokens = σ(difference)
    for (std::size_t d = h * kHeadDim; d < (h + 1) * kHeadDim; ++d) {
      difference += static_cast<double>(c.query[d] * (c.key[d] - p.key[d]));
    }
    const float p_current = Sigmoid(difference * 0.125, f.sigmoid_table);
    for (std::size_t d = h * kHeadDim; d < (h + 1) * kHeadDim; ++d) {
      context[d] = p_current * c.value[d] + (1.0F - p_current) * p.value[d];
    }
  }
  MaybeRound(w, f, Activation::kValueOut, &context);  // the engine keeps the context at s_v
  Linear(w.attention_out, context, false, &attended);
  MaybeRound(w, f, Activation::kAttentionOutput, &attended);
  Linear(w.pol1, attended, true, &hidden);
  MaybeRound(w, f, Activation::kPolicyHiddenOut, &hidden);
  Linear(w.pol2, hidden, false, &logit);
  return Sigmoid(static_cast<double>(logit[0]), f.sigmoid_table);
}

float Infer(const NetworkWeights& w, const Fault& f, const TokenPair& s) {
  return Decide(w, f, Encode(w, f, s.current), Encode(w, f, s.previous));
}

double MaxError(const NetworkWeights& exact, const NetworkWeights& w, const Fault& f,
                const std::vector<train::RecordedState>& states) {
  double worst = 0.0;
  for (const train::RecordedState& s : states) {
    const float a = Infer(exact, Fault{}, s.observation);
    worst = std::max(worst, static_cast<double>(std::fabs(Infer(w, f, s.observation) - a)));
  }
  return worst;
}

// Per-channel int8 weights, max|w| / 127 (the engine before issue 6).
template <int kIn, int kOut>
void ToInt8(LinearWeights<kIn, kOut>* l) {
  for (std::size_t row = 0; row < l->weight.size(); row += kIn) {
    const std::span<float> w(l->weight.data() + row, kIn);
    float max_abs = 0.0F;
    for (const float v : w) max_abs = std::max(max_abs, std::fabs(v));
    const float s = max_abs > 0.0F ? max_abs / 127.0F : 1.0F;
    for (float& v : w) v = std::round(v / s) * s;
  }
}

// The engine's int16 weights back in float: s_w = m · s_out / s_in (quantize.h).
template <int kIn, int kOut>
void ToEngineWeights(const QuantLinear<kIn, kOut>& q, double s_in, double s_out,
                     LinearWeights<kIn, kOut>* l) {
  for (int o = 0; o < kOut; ++o) {
    const QuantMultiplier m = q.multiplier[static_cast<std::size_t>(o)];
    const double s_w = std::ldexp(static_cast<double>(m.multiplier), m.shift - 31) * s_out / s_in;
    for (int i = 0; i < kIn; ++i) {
      const auto at = static_cast<std::size_t>(o * kIn + i);
      l->weight[at] = static_cast<float>(q.weight[at] * s_w);
    }
  }
}

// Calls f(float layer, its quantised twin, input scale, output scale) for layer `index` of
// kLayers (0..10, the inference layers), with the scales quantize.cc uses.
template <class F>
void ForLayer(NetworkWeights* w, const QuantNetwork& q, std::size_t index, F f) {
  const auto s = [&](Activation a) {
    return static_cast<double>(w->metadata.activation_scales[static_cast<std::size_t>(a)]);
  };
  using A = Activation;
  switch (index) {
    case 0:
      // The engine's pair input is s_input · 2^-kInputFractionBits (quantize.h).
      f(&w->pair, q.pair, std::ldexp(s(A::kInputs), -kInputFractionBits), s(A::kPairOut));
      break;
    case 1:
      f(&w->fc1, q.fc1, s(A::kPairOut), s(A::kFc1Out));
      break;
    case 2:
      f(&w->fc2, q.fc2, s(A::kFc1Out), s(A::kFc2Out));
      break;
    case 3:
      f(&w->neck1, q.neck1, s(A::kFc2Out), s(A::kNeck1Out));
      break;
    case 4:
      f(&w->neck2, q.neck2, s(A::kNeck1Out), s(A::kNeck2Out));
      break;
    case 5:
      f(&w->query, q.query, s(A::kNeck2Out), s(A::kQueryOut));
      break;
    case 6:
      f(&w->key, q.key, s(A::kNeck2Out), s(A::kKeyOut));
      break;
    case 7:
      f(&w->value, q.value, s(A::kNeck2Out), s(A::kValueOut));
      break;
    case 8:
      f(&w->attention_out, q.attention_out, s(A::kValueOut), s(A::kAttentionOutput));
      break;
    case 9:
      f(&w->pol1, q.pol1, s(A::kAttentionOutput), s(A::kPolicyHiddenOut));
      break;
    default:
      f(&w->pol2, q.pol2, s(A::kPolicyHiddenOut), std::ldexp(1.0, -kLogitFractionBits));
      break;
  }
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "doa-nn-parity-probe: %s\n", message.c_str());
  return 1;
}

int Run(const std::string& weights_path, const std::string& states_path) {
  Result<std::unique_ptr<NetworkWeights>> loaded = ReadNetworkFile(weights_path);
  if (!loaded) return Fail(loaded.error().message);
  Result<std::vector<train::RecordedState>> states = train::ReadRecordedStates(states_path);
  if (!states) return Fail(states.error().message);
  if (states->empty()) return Fail(states_path + ": no states");
  Result<std::unique_ptr<QuantNetwork>> quant = QuantizeNetwork(**loaded);
  if (!quant) return Fail(quant.error().message);
  const NetworkWeights& w = **loaded;
  const QuantNetwork& q = **quant;
  const auto& scales = w.metadata.activation_scales;
  std::printf("%s, %zu states of %s\n\n", weights_path.c_str(), states->size(),
              states_path.c_str());

  std::array<std::array<float, kActivationCount>, 2> max_abs{};  // [calibration, held out]
  for (std::size_t i = 0; i < states->size(); ++i) {
    TrackActivationMaxAbs(w, (*states)[i].observation, &max_abs[i % 2]);
  }
  std::printf("activation   scale       max|v| calib  max|v| held  held / int16 range\n");
  for (std::size_t a = 0; a < kActivationCount; ++a) {
    std::printf("%-10s  %10.4g  %12.4g  %11.4g  %6.3f\n", kActivationNames[a],
                static_cast<double>(scales[a]), static_cast<double>(max_abs[0][a]),
                static_cast<double>(max_abs[1][a]),
                static_cast<double>(max_abs[1][a] / (32767.0F * scales[a])));
  }

  std::printf("\nmax |a - a_float| with one error source\n");
  for (int a = 0; a < kActivationCount; ++a) {
    Fault f;
    f.activation = a;
    std::printf("  activation %-9s int16     %.3g\n", kActivationNames[a],
                MaxError(w, w, f, *states));
  }
  std::array<float, 4> group_max{};
  for (const train::RecordedState& st : *states) {
    for (const TokenInput* t : {&st.observation.current, &st.observation.previous}) {
      for (std::size_t i = 0; i < t->values.size(); ++i) {
        group_max[i % 4] = std::max(group_max[i % 4], std::fabs(t->values[i]));
      }
    }
  }
  for (unsigned g = 0; g < 4; ++g) {
    Fault f;
    f.input_groups = 1U << g;
    std::printf("  input %-5s (max|v| %8.4g)  int16     %.3g\n", kInputGroupNames[g],
                static_cast<double>(group_max[g]), MaxError(w, w, f, *states));
  }
  for (const int bits : {4, 8, 12}) {
    Fault f;
    f.input_groups = 0xFU;
    f.input_step = std::ldexp(1.0F, -bits);
    std::printf("  inputs at s_input / 2^%-2d          %.3g\n", bits, MaxError(w, w, f, *states));
  }
  Fault table;
  table.sigmoid_table = true;
  std::printf("  sigmoid table (Q12 -> Q15)      %.3g\n", MaxError(w, w, table, *states));
  for (std::size_t l = 0; l <= 10; ++l) {
    NetworkWeights int8 = w;
    NetworkWeights engine = w;
    ForLayer(&int8, q, l, [](auto* layer, const auto&, double, double) { ToInt8(layer); });
    ForLayer(&engine, q, l, [](auto* layer, const auto& quantised, double s_in, double s_out) {
      ToEngineWeights(quantised, s_in, s_out, layer);
    });
    std::printf("  weights    %-9s int8 %-9.3g int16 (engine) %.3g\n",
                std::string(kLayers[l].name).c_str(), MaxError(w, int8, Fault{}, *states),
                MaxError(w, engine, Fault{}, *states));
  }
  const FixedEngine fixed(q, KernelKind::kOptimized);
  const FloatEngine reference(w, KernelKind::kReference);
  double worst = 0.0;
  std::size_t worst_state = 0;
  for (std::size_t i = 0; i < states->size(); ++i) {
    const TokenPair& s = (*states)[i].observation;
    const double e = std::fabs(fixed.InferQ15(s.current, s.previous) / 32768.0 -
                               static_cast<double>(reference.Infer(s.current, s.previous)));
    if (e > worst) {
      worst = e;
      worst_state = i;
    }
  }
  std::printf("\nfixed engine (all sources): max |a - a_float| %.3g, worst state %zu\n", worst,
              worst_state);
  return 0;
}

}  // namespace
}  // namespace doa::nn

int main(int argc, char** argv) {
  std::string weights;
  std::string states;
  CLI::App app{
      "Where the fixed-point engine's error on a comes from, on recorded states: per "
      "activation its scale and range, and max |da| with one source of error at a time.",
      "doa-nn-parity-probe"};
  app.add_option("--weights", weights, "the network (.doaw)")->required();
  app.add_option("--states", states, "recorded states (a training run's final/states.bin)")
      ->required();
  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;
  return doa::nn::Run(weights, states);
}
