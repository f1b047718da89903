// The engines against torch's goldens (tests/nn/data, written by doa-nn-golden): float within
// 1e-5 on a, fixed point within a 2e-3 budget, every mismatch printed; and the fixed-point
// outputs hashed against a committed value, so x86-64 and qemu-aarch64 must agree bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "nn/engine/fixed_engine.h"
#include "nn/engine/float_engine.h"
#include "nn/engine/float_reference.h"
#include "nn/engine/quantize.h"
#include "nn/weights/network_file.h"
#include "tests/nn/test_support.h"

namespace doa::nn {
namespace {

constexpr double kFloatBudget = 1e-5;   // |a_engine − a_torch|, float engines
constexpr double kFixedBudget = 2e-3;   // |a_fixed − a_torch|, fixed-point engine
constexpr double kCriticBudget = 1e-4;  // critic value, float reference vs torch (double)
// FNV-1a 64 of every golden case's fixed-point query/key/value features and a in Q15.
constexpr std::uint64_t kExpectedFixedHash = 0x1be0d0b496fbf6feULL;

class GoldenTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Result<std::unique_ptr<NetworkWeights>> w =
        ReadNetworkFile(testing::GoldenDir() + "/golden.doaw");
    ASSERT_TRUE(w.ok()) << w.error().message;
    weights_ = std::move(*w);
    Result<std::vector<testing::GoldenCase>> c =
        testing::ReadGoldenCases(testing::GoldenDir() + "/golden_cases.txt");
    ASSERT_TRUE(c.ok()) << c.error().message;
    cases_ = std::move(*c);
    ASSERT_GE(cases_.size(), 16U);
  }
  std::unique_ptr<NetworkWeights> weights_;
  std::vector<testing::GoldenCase> cases_;
};

TEST_F(GoldenTest, FloatEnginesMatchTorch) {
  for (const KernelKind kind : {KernelKind::kReference, KernelKind::kOptimized}) {
    const FloatEngine engine(*weights_, kind);
    double worst = 0.0;
    for (std::size_t i = 0; i < cases_.size(); ++i) {
      const double a = engine.Infer(cases_[i].tokens.current, cases_[i].tokens.previous);
      worst = std::max(worst, std::fabs(a - cases_[i].a));
      EXPECT_NEAR(a, cases_[i].a, kFloatBudget) << "case " << i << " kernel " << KernelName(kind)
                                                << ": engine " << a << " torch " << cases_[i].a;
    }
    std::printf("float %s: max |a - torch| = %.3g over %zu cases (budget %.0e)\n",
                std::string(KernelName(kind)).c_str(), worst, cases_.size(), kFloatBudget);
  }
}

TEST_F(GoldenTest, CriticMatchesTorch) {
  for (std::size_t i = 0; i < cases_.size(); ++i) {
    TokenTrace current;
    ReferenceEncode(*weights_, cases_[i].tokens.current, &current);
    EXPECT_NEAR(ReferenceCritic(*weights_, current), cases_[i].value, kCriticBudget)
        << "case " << i;
  }
}

TEST_F(GoldenTest, FixedEngineWithinBudget) {
  Result<std::unique_ptr<QuantNetwork>> q = QuantizeNetwork(*weights_);
  ASSERT_TRUE(q.ok()) << q.error().message;
  for (const KernelKind kind : {KernelKind::kReference, KernelKind::kOptimized}) {
    const FixedEngine engine(**q, kind);
    double worst = 0.0;
    for (std::size_t i = 0; i < cases_.size(); ++i) {
      const double a =
          engine.InferQ15(cases_[i].tokens.current, cases_[i].tokens.previous) / 32768.0;
      worst = std::max(worst, std::fabs(a - cases_[i].a));
      EXPECT_NEAR(a, cases_[i].a, kFixedBudget) << "case " << i << " kernel " << KernelName(kind)
                                                << ": fixed " << a << " torch " << cases_[i].a;
    }
    std::printf("fixed %s: max |a - torch| = %.3g over %zu cases (budget %.0e)\n",
                std::string(KernelName(kind)).c_str(), worst, cases_.size(), kFixedBudget);
  }
}

void HashBytes(std::uint64_t* hash, std::int64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) {
    *hash ^= static_cast<std::uint8_t>(static_cast<std::uint64_t>(value) >> (8 * i));
    *hash *= 0x100000001b3ULL;
  }
}

TEST_F(GoldenTest, FixedPointHashIsPlatformIndependent) {
  Result<std::unique_ptr<QuantNetwork>> q = QuantizeNetwork(*weights_);
  ASSERT_TRUE(q.ok()) << q.error().message;
  const FixedEngine engine(**q, KernelKind::kOptimized);
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const testing::GoldenCase& c : cases_) {
    FixedTokenFeatures current;
    FixedTokenFeatures previous;
    engine.Encode(c.tokens.current, &current);
    engine.Encode(c.tokens.previous, &previous);
    for (const auto* f : {&current, &previous}) {
      for (const std::int16_t v : f->query) HashBytes(&hash, v, 2);
      for (const std::int16_t v : f->key) HashBytes(&hash, v, 2);
      for (const std::int16_t v : f->value) HashBytes(&hash, v, 2);
    }
    HashBytes(&hash, engine.DecideQ15(current, previous), 4);
  }
  EXPECT_EQ(hash, kExpectedFixedHash) << "fixed-point hash 0x" << std::hex << hash;
}

}  // namespace
}  // namespace doa::nn
