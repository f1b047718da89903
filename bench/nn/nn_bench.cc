// DOA inference cost: float vs fixed point, reference vs optimised kernels, per filter update
// (encode the current token, attend over the cached previous one) and from scratch (both tokens).
// Besides Google Benchmark's mean, each call is timed on its own so the counters give the
// median, the maximum and max/median (the design's jitter target: ≤ 1.5).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "common/source_paths.h"
#include "nn/engine/calibrate.h"
#include "nn/engine/fixed_engine.h"
#include "nn/engine/float_engine.h"
#include "nn/engine/quantize.h"
#include "nn/weights/network_file.h"

namespace doa::nn {
namespace {

constexpr int kInputs = 64;

struct Fixture {
  std::vector<TokenPair> inputs;
  std::unique_ptr<NetworkWeights> weights;
  std::unique_ptr<QuantNetwork> quant;

  Fixture() {
    std::mt19937 prng(42);
    std::uniform_real_distribution<float> uniform(-3.0F, 3.0F);
    inputs.resize(kInputs);
    for (TokenPair& p : inputs) {
      for (float& v : p.current.values) v = uniform(prng);
      for (float& v : p.previous.values) v = uniform(prng);
    }
    // The golden weights when the source tree is there, else the same kind of random weights.
    Result<std::unique_ptr<NetworkWeights>> golden =
        ReadNetworkFile(std::string(doa::SourceDirectory()) + "/tests/nn/data/golden.doaw");
    if (golden) {
      weights = std::move(*golden);
    } else {
      weights = std::make_unique<NetworkWeights>();
      for (std::size_t l = 0; l < kLayers.size(); ++l) {
        const float bound = 1.0F / std::sqrt(static_cast<float>(kLayers[l].inputs));
        std::uniform_real_distribution<float> w(-bound, bound);
        const LayerView view = Layer(*weights, l);
        for (float& x : view.weight) x = w(prng);
        for (float& x : view.bias) x = w(prng);
      }
      CalibrateActivationScales(inputs, weights.get());
    }
    Result<std::unique_ptr<QuantNetwork>> quantized = QuantizeNetwork(*weights);
    quant = std::move(quantized.value());
  }
};

const Fixture& GetFixture() {
  static const Fixture fixture;
  return fixture;
}

double ThreadCpuNs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
}

void ReportSpread(benchmark::State& state, const char* prefix, std::vector<double>* ns) {
  if (ns->empty()) return;
  std::sort(ns->begin(), ns->end());
  const double median = (*ns)[ns->size() / 2];
  const std::string p(prefix);
  state.counters[p + "median_ns"] = median;
  state.counters[p + "p99_ns"] = (*ns)[ns->size() * 99 / 100];
  state.counters[p + "max_ns"] = ns->back();
  state.counters[p + "max/median"] = ns->back() / median;
}

// Runs `call(i)` once per iteration and times each call twice: wall clock (what a real-time
// thread on an isolated core sees) and this thread's CPU time (the same without preemption by
// other processes, which dominates the wall-clock maximum on a shared machine).
template <class Call>
void TimeCalls(benchmark::State& state, Call call) {
  std::vector<double> wall_ns;
  std::vector<double> cpu_ns;
  wall_ns.reserve(1 << 20);
  cpu_ns.reserve(1 << 20);
  int i = 0;
  for (auto _ : state) {
    const double c0 = ThreadCpuNs();
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(call(i));
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = ThreadCpuNs();
    if (wall_ns.size() < wall_ns.capacity()) {
      wall_ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
      cpu_ns.push_back(c1 - c0);
    }
    i = (i + 1) % kInputs;
  }
  ReportSpread(state, "", &wall_ns);
  ReportSpread(state, "cpu_", &cpu_ns);
}

void BM_FloatUpdate(benchmark::State& state) {
  const Fixture& f = GetFixture();
  const FloatEngine engine(*f.weights, static_cast<KernelKind>(state.range(0)));
  state.SetLabel(std::string(KernelName(engine.kernel())));
  FloatTokenFeatures previous;
  engine.Encode(f.inputs[0].previous, &previous);
  TimeCalls(state, [&](int i) {
    FloatTokenFeatures current;
    engine.Encode(f.inputs[static_cast<std::size_t>(i)].current, &current);
    const float a = engine.Decide(current, previous);
    previous = current;
    return a;
  });
}

void BM_FloatBothTokens(benchmark::State& state) {
  const Fixture& f = GetFixture();
  const FloatEngine engine(*f.weights, static_cast<KernelKind>(state.range(0)));
  state.SetLabel(std::string(KernelName(engine.kernel())));
  TimeCalls(state, [&](int i) {
    const TokenPair& p = f.inputs[static_cast<std::size_t>(i)];
    return engine.Infer(p.current, p.previous);
  });
}

void BM_FixedUpdate(benchmark::State& state) {
  const Fixture& f = GetFixture();
  const FixedEngine engine(*f.quant, static_cast<KernelKind>(state.range(0)));
  state.SetLabel(std::string(KernelName(engine.kernel())));
  FixedTokenFeatures previous;
  engine.Encode(f.inputs[0].previous, &previous);
  TimeCalls(state, [&](int i) {
    FixedTokenFeatures current;
    engine.Encode(f.inputs[static_cast<std::size_t>(i)].current, &current);
    const std::int32_t a = engine.DecideQ15(current, previous);
    previous = current;
    return a;
  });
}

void BM_FixedBothTokens(benchmark::State& state) {
  const Fixture& f = GetFixture();
  const FixedEngine engine(*f.quant, static_cast<KernelKind>(state.range(0)));
  state.SetLabel(std::string(KernelName(engine.kernel())));
  TimeCalls(state, [&](int i) {
    const TokenPair& p = f.inputs[static_cast<std::size_t>(i)];
    return engine.InferQ15(p.current, p.previous);
  });
}

constexpr int kReference = static_cast<int>(KernelKind::kReference);
constexpr int kOptimized = static_cast<int>(KernelKind::kOptimized);
BENCHMARK(BM_FloatUpdate)->Arg(kReference)->Arg(kOptimized);
BENCHMARK(BM_FixedUpdate)->Arg(kReference)->Arg(kOptimized);
BENCHMARK(BM_FloatBothTokens)->Arg(kReference)->Arg(kOptimized);
BENCHMARK(BM_FixedBothTokens)->Arg(kReference)->Arg(kOptimized);

}  // namespace
}  // namespace doa::nn

BENCHMARK_MAIN();
