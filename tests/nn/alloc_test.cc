// No allocation in the per-scan path: this binary replaces the global operator new and counts
// calls across 1000 inferences of every engine after warm-up.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "nn/engine/fixed_engine.h"
#include "nn/engine/float_engine.h"
#include "nn/engine/quantize.h"
#include "nn/factor_source/network_source.h"
#include "tests/nn/test_support.h"

namespace {
std::atomic<long> g_allocations{0};

void* Allocate(std::size_t size, std::size_t alignment) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t rounded = (size + alignment - 1) / alignment * alignment;
  void* p = alignment <= alignof(std::max_align_t)
                ? std::malloc(size == 0 ? 1 : size)
                : std::aligned_alloc(alignment, rounded == 0 ? alignment : rounded);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t size) { return Allocate(size, alignof(std::max_align_t)); }
void* operator new[](std::size_t size) { return Allocate(size, alignof(std::max_align_t)); }
void* operator new(std::size_t size, std::align_val_t a) {
  return Allocate(size, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t size, std::align_val_t a) {
  return Allocate(size, static_cast<std::size_t>(a));
}
// GCC 12 pairs `delete` with the standard operator new when it inlines these replacements into
// a deleting destructor and warns that free() gets a pointer from operator new
// (-Wmismatched-new-delete; seen in the tsan preset at -O1). Here operator new is Allocate(),
// i.e. malloc or aligned_alloc, so free() is the matching release.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace doa::nn {
namespace {

TEST(AllocationTest, CountingWorks) {
  const long before = g_allocations.load();
  auto* p = new int(3);
  EXPECT_EQ(g_allocations.load(), before + 1);
  delete p;
}

TEST(AllocationTest, NoAllocationAcrossThousandInferences) {
  std::mt19937 prng(42);
  const std::vector<TokenPair> samples = testing::RandomTokenPairs(prng, 8);
  const std::unique_ptr<NetworkWeights> weights = testing::RandomNetwork(prng, samples);
  Result<std::unique_ptr<QuantNetwork>> quant = QuantizeNetwork(*weights);
  ASSERT_TRUE(quant.ok());
  const FloatEngine float_engine(*weights, KernelKind::kOptimized);
  const FixedEngine fixed_engine(**quant, KernelKind::kOptimized);
  FloatTokenFeatures float_previous;
  FixedTokenFeatures fixed_previous;
  float_engine.Encode(samples[0].previous, &float_previous);
  fixed_engine.Encode(samples[0].previous, &fixed_previous);
  float sum = 0.0F;
  auto step = [&](int i) {
    const TokenInput& token = samples[static_cast<std::size_t>(i) % samples.size()].current;
    FloatTokenFeatures float_current;
    FixedTokenFeatures fixed_current;
    float_engine.Encode(token, &float_current);
    fixed_engine.Encode(token, &fixed_current);
    sum += float_engine.Decide(float_current, float_previous) +
           fixed_engine.Decide(fixed_current, fixed_previous);
    float_previous = float_current;
    fixed_previous = fixed_current;
  };
  for (int i = 0; i < 10; ++i) step(i);  // warm-up
  const long before = g_allocations.load();
  for (int i = 0; i < 1000; ++i) step(i);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(sum, 0.0F);
}

TEST(AllocationTest, NetworkSourceDoesNotAllocatePerUpdate) {
  std::mt19937 prng(42);
  const std::vector<TokenPair> samples = testing::RandomTokenPairs(prng, 8);
  const std::unique_ptr<NetworkWeights> weights = testing::RandomNetwork(prng, samples);
  std::vector<slam::ParticleRecord> particles(kParticles);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (const EngineKind engine : {EngineKind::kFloat, EngineKind::kFixed}) {
    Result<std::unique_ptr<NetworkSource>> source =
        NetworkSource::FromWeights(*weights, engine, KernelKind::kOptimized);
    ASSERT_TRUE(source.ok());
    slam::UpdateRecord update;
    update.particles = particles;
    double sum = 0.0;
    long before = 0;
    for (int i = 0; i < 1010; ++i) {
      if (i == 10) before = g_allocations.load();  // after warm-up
      for (slam::ParticleRecord& p : particles) {
        p.motion_pose = {0.1 * unit(prng), 0.1 * unit(prng), 0.01 * unit(prng)};
        p.matched_pose = {p.motion_pose.x_m + 0.05, p.motion_pose.y_m, p.motion_pose.yaw_rad};
      }
      sum += (*source)->FactorFor(update);
    }
    EXPECT_EQ(g_allocations.load() - before, 0);
    EXPECT_GT(sum, 0.0);
  }
}

}  // namespace
}  // namespace doa::nn
