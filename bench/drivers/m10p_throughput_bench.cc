// Parser + scan assembler throughput on a synthetic M10P stream (the real encoder's bytes),
// reported in MB/s and as a multiple of the 500000-baud link rate (50 kB/s with 8N1), measured
// in the same run: `x_link_rate` = processed bytes per CPU second / 50000, and `rev_us` = CPU
// microseconds per decoded revolution (1667 points). The machine is shared, so CPU time (what
// Google Benchmark's bytes_per_second also uses) is the honest cost, not wall time.
#include <benchmark/benchmark.h>
#include <time.h>

#include <cmath>
#include <random>
#include <vector>

#include "drivers/m10p/m10p_decoder.h"
#include "drivers/m10p/m10p_stream_writer.h"

namespace {

constexpr double kLinkBytesPerSecond = 500000.0 / 10.0;  // 8N1: 10 bits per byte

std::vector<std::uint8_t> MakeStream(std::size_t revolutions, double garbage_fraction) {
  doa::m10p::M10pStreamWriter writer({});
  std::vector<std::uint8_t> bytes;
  std::vector<double> ranges;
  std::mt19937 prng(42);
  std::uniform_real_distribution<double> range(0.1, 30.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> byte(0, 255);
  for (std::size_t p = 0; p < revolutions * 24; ++p) {
    ranges.resize(writer.plan().point_count);
    for (double& r : ranges)
      r = unit(prng) < 0.03 ? static_cast<double>(doa::kNoReturnRange) : range(prng);
    writer.AppendPacket(ranges, bytes);
    if (unit(prng) < garbage_fraction) {
      for (int g = 0; g < 40; ++g) bytes.push_back(static_cast<std::uint8_t>(byte(prng)));
    }
  }
  return bytes;
}

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

class CountingSink : public doa::m10p::ScanSink {
 public:
  void OnScan(const doa::LaserScan& scan) override {
    ++scans;
    benchmark::DoNotOptimize(scan.range_m[scan.beam_count / 2]);
  }
  std::int64_t scans = 0;
};

void Run(benchmark::State& state, double garbage_fraction) {
  const auto chunk = static_cast<std::size_t>(state.range(0));
  const std::vector<std::uint8_t> stream = MakeStream(12, garbage_fraction);  // 1 s of lidar
  CountingSink sink;
  doa::m10p::M10pDecoder decoder;
  std::int64_t stamp_ns = 0;
  double cpu_s = 0.0;
  for (auto _ : state) {
    const double start_s = ThreadCpuSeconds();
    for (std::size_t pos = 0; pos < stream.size(); pos += chunk) {
      const std::size_t n = std::min(chunk, stream.size() - pos);
      stamp_ns += static_cast<std::int64_t>(n) * 20'000;
      decoder.Feed(std::span<const std::uint8_t>(stream.data() + pos, n), stamp_ns, sink);
    }
    cpu_s += ThreadCpuSeconds() - start_s;
  }
  const auto bytes = static_cast<double>(stream.size()) * static_cast<double>(state.iterations());
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  if (cpu_s > 0.0 && sink.scans > 0) {
    state.counters["MB_per_s"] = bytes / cpu_s * 1e-6;
    state.counters["x_link_rate"] = bytes / cpu_s / kLinkBytesPerSecond;
    state.counters["rev_us"] = cpu_s / static_cast<double>(sink.scans) * 1e6;
  }
}

void BM_M10pDecode(benchmark::State& state) { Run(state, 0.0); }
void BM_M10pDecodeWithGarbage(benchmark::State& state) { Run(state, 0.1); }

// Read sizes: 1 byte (worst case), 64, a typical serial read of 256-512, one whole second.
BENCHMARK(BM_M10pDecode)->Arg(1)->Arg(64)->Arg(512)->Arg(1 << 20);
BENCHMARK(BM_M10pDecodeWithGarbage)->Arg(512);

}  // namespace

BENCHMARK_MAIN();
