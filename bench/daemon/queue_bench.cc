// The daemon's inter-thread plumbing: SPSC queue push+pop on one thread (the cost a reader pays
// per item), two-thread throughput through a small ring, a whole 16 kB LaserScan through each
// drop policy (plain copy vs. atomic-word copy), and seqlock store/load.
#include <benchmark/benchmark.h>

#include <atomic>
#include <thread>

#include "common/laser_scan.h"
#include "common/odometry_sample.h"
#include "daemon/lidar_reader.h"
#include "daemon/seqlock.h"
#include "daemon/slam_worker.h"
#include "daemon/spsc_queue.h"

namespace doa::daemon {
namespace {

template <DropPolicy kPolicy>
void BM_PushPopOdometrySample(benchmark::State& state) {
  SpscQueue<OdometrySample, kPolicy> queue(256);
  OdometrySample sample;
  OdometrySample out;
  for (auto _ : state) {
    sample.stamp_ns += 20'000'000;
    benchmark::DoNotOptimize(queue.try_push(sample));
    benchmark::DoNotOptimize(queue.try_pop(out));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PushPopOdometrySample<DropPolicy::kDropNewest>);
BENCHMARK(BM_PushPopOdometrySample<DropPolicy::kDropOldest>);

template <DropPolicy kPolicy>
void BM_PushPopScan(benchmark::State& state) {
  SpscQueue<ReceivedScan, kPolicy> queue(4);
  auto scan = std::make_unique<ReceivedScan>();
  auto out = std::make_unique<ReceivedScan>();
  scan->scan.beam_count = 1667;
  for (auto _ : state) {
    benchmark::DoNotOptimize(queue.try_push(*scan));
    benchmark::DoNotOptimize(queue.try_pop(*out));
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(sizeof(ReceivedScan)));
}
BENCHMARK(BM_PushPopScan<DropPolicy::kDropNewest>);
BENCHMARK(BM_PushPopScan<DropPolicy::kDropOldest>);

// Producer and consumer on two threads through a 64-slot ring (both cores busy: run it on a
// quiet machine). Items/s is the consumer's rate.
template <DropPolicy kPolicy>
void BM_TwoThreadThroughput(benchmark::State& state) {
  constexpr std::int64_t kItems = 200'000;
  for (auto _ : state) {
    SpscQueue<std::uint64_t, kPolicy> queue(64);
    std::atomic<bool> done{false};
    std::thread producer([&] {
      for (std::uint64_t i = 0; i < static_cast<std::uint64_t>(kItems); ++i) {
        while (!queue.has_room()) {
        }
        (void)queue.try_push(i);
      }
      done.store(true, std::memory_order_release);
    });
    std::uint64_t value = 0;
    std::int64_t received = 0;
    while (received < kItems) {
      if (queue.try_pop(value)) ++received;
    }
    producer.join();
    benchmark::DoNotOptimize(value);
  }
  state.SetItemsProcessed(state.iterations() * kItems);
}
BENCHMARK(BM_TwoThreadThroughput<DropPolicy::kDropNewest>)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TwoThreadThroughput<DropPolicy::kDropOldest>)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_SeqlockStoreLoad(benchmark::State& state) {
  Seqlock<ScanPose> cell;
  ScanPose pose;
  for (auto _ : state) {
    ++pose.readings;
    cell.Store(pose);
    benchmark::DoNotOptimize(cell.Load());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SeqlockStoreLoad);

}  // namespace
}  // namespace doa::daemon

BENCHMARK_MAIN();
