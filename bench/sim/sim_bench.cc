// The simulator's speed: one lidar revolution (1667 ray casts while the robot moves, packet
// encoding, the real M10P decoder, the CAN frames and the real odometry integrator) per
// iteration, reported as simulated seconds per wall second (`x_realtime`; a revolution is 1/12 s
// of simulated time). Also the bare ray cast.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>

#include "sim/ray_caster.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace {

void BM_SimulateRevolution(benchmark::State& state, const char* name) {
  auto scenario = doa::sim::LoadScenario(name);
  if (!scenario) {
    state.SkipWithError(scenario.error().message.c_str());
    return;
  }
  auto sim = doa::sim::Simulator::Create(*scenario).value();
  auto frame = std::make_unique<doa::sim::SimFrame>();
  for (auto _ : state) {
    if (!sim->Next(*frame)) {
      state.PauseTiming();
      sim = doa::sim::Simulator::Create(*scenario).value();
      state.ResumeTiming();
      sim->Next(*frame);
    }
    benchmark::DoNotOptimize(frame->scan.range_m[0]);
  }
  const double simulated_s = static_cast<double>(state.iterations()) / 12.0;
  state.counters["x_realtime"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
  state.counters["beams"] = static_cast<double>(frame->scan.beam_count);
}
BENCHMARK_CAPTURE(BM_SimulateRevolution, office, "eval-office")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SimulateRevolution, featureless_corridor, "eval-corridor-featureless-60m")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SimulateRevolution, junctions_loop, "eval-junctions-loop")
    ->Unit(benchmark::kMicrosecond);

void BM_RayCast(benchmark::State& state) {
  auto scenario = doa::sim::LoadScenario("eval-office");
  if (!scenario) {
    state.SkipWithError(scenario.error().message.c_str());
    return;
  }
  const doa::sim::RayCaster caster(scenario->world);
  std::mt19937 prng(42);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159);
  std::vector<doa::sim::Vec2> dirs(4096);
  for (auto& d : dirs) {
    const double a = angle(prng);
    d = {std::cos(a), std::sin(a)};
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const doa::sim::RayHit hit = caster.Cast({8.0, 6.0}, dirs[i++ & 4095], 26.0);
    benchmark::DoNotOptimize(hit.range_m);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_RayCast);

}  // namespace

BENCHMARK_MAIN();
