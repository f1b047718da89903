// Filter benchmarks on an M10P-like 1667-beam scan: score(), one particle's scan match and a full
// 30-particle update (matching, weights, resampling, map registration), for several beam
// decimations. Run: build/<dir>/bench/slam_bench (slam/README.md has the numbers).
#include <benchmark/benchmark.h>

#include "bench/slam/m10p_scene.h"
#include "slam/scan_matcher.h"
#include "slam/scan_registration.h"

namespace doa::slam::bench {
namespace {

// A map built from the first scans of the scene at their true poses.
struct MatchFixture {
  explicit MatchFixture(int beam_step) : map(pool, 0.05), matcher(config.matcher, Pose2D{}) {
    scene = MakeScene(40);
    for (int i = 0; i < 30; ++i) {
      RegistrationBeams reg;
      const LaserScan& s = scene.scans[static_cast<std::size_t>(i)];
      PrepareRegistrationBeams(s, ResolveRangeLimits(config, s), true, false, 0.05, reg);
      RegisterScan(map, reg, scene.poses[static_cast<std::size_t>(i)]);
    }
    const LaserScan& probe = scene.scans[35];
    PrepareMatchBeams(probe, ResolveRangeLimits(config, probe), 0.05,
                      config.matcher.free_cell_ratio, beam_step, beams);
    truth = scene.poses[35];
  }
  FilterConfig config;
  TilePool pool;
  OccupancyGrid map;
  ScanMatcher matcher;
  Scene scene;
  BeamSet beams;
  Pose2D truth;
};

void BM_Score(benchmark::State& state) {
  MatchFixture f(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(f.matcher.Score(f.map, f.beams, f.truth));
  state.counters["beams"] = f.beams.count;
}
BENCHMARK(BM_Score)->Arg(1)->Arg(4)->Arg(8)->Unit(benchmark::kMicrosecond);

void BM_MatchOneParticle(benchmark::State& state) {
  MatchFixture f(static_cast<int>(state.range(0)));
  const Pose2D start{f.truth.x_m + 0.04, f.truth.y_m - 0.03, f.truth.yaw_rad + 0.02};
  int evaluations = 0;
  for (auto _ : state) {
    Pose2D best;
    benchmark::DoNotOptimize(f.matcher.Optimize(f.map, f.beams, start, best, &evaluations));
  }
  state.counters["beams"] = f.beams.count;
  state.counters["evaluations"] = evaluations;
}
BENCHMARK(BM_MatchOneParticle)->Arg(1)->Arg(4)->Arg(8)->Unit(benchmark::kMicrosecond);

// Full updates: the filter runs through the scene, each reading an update.
void BM_Update30Particles(benchmark::State& state) {
  const bool selection = state.range(0) != 0;
  const Scene scene = MakeScene(400);
  auto filter = std::make_unique<ParticleFilter>(M10pConfig(selection), 42);
  std::size_t i = 0;
  for (; i < 20; ++i) {  // warm-up: a map to match against, pools filled
    if (filter->AddReading(scene.scans[i], scene.poses[i])) (void)filter->CompleteUpdate(0.0);
  }
  for (auto _ : state) {
    if (i >= scene.scans.size()) {
      state.PauseTiming();
      filter = std::make_unique<ParticleFilter>(M10pConfig(selection), 42);
      for (i = 0; i < 20; ++i) {
        if (filter->AddReading(scene.scans[i], scene.poses[i])) (void)filter->CompleteUpdate(0.0);
      }
      state.ResumeTiming();
    }
    if (filter->AddReading(scene.scans[i], scene.poses[i])) {
      benchmark::DoNotOptimize(filter->CompleteUpdate(0.0));
    }
    ++i;
  }
}
// Arg 0: every beam (GMapping); 1: the operating point's beam selection.
BENCHMARK(BM_Update30Particles)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace doa::slam::bench

BENCHMARK_MAIN();
