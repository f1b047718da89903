// The engines on seeded random networks: optimised kernels against the reference, the fixed
// point against the float reference, the fixed-point primitives, and the normalisation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "nn/engine/fixed_engine.h"
#include "nn/engine/float_engine.h"
#include "nn/engine/float_reference.h"
#include "nn/engine/normalize.h"
#include "nn/engine/quantize.h"
#include "nn/engine/requantize.h"
#include "tests/nn/test_support.h"

namespace doa::nn {
namespace {

class EngineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 prng(42);
    samples_ = testing::RandomTokenPairs(prng, 40);
    weights_ = testing::RandomNetwork(prng, samples_);
  }
  std::vector<TokenPair> samples_;
  std::unique_ptr<NetworkWeights> weights_;
};

TEST_F(EngineTest, OptimizedFloatKernelMatchesReference) {
  const FloatEngine reference(*weights_, KernelKind::kReference);
  const FloatEngine optimized(*weights_, KernelKind::kOptimized);
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    FloatTokenFeatures r;
    FloatTokenFeatures o;
    reference.Encode(samples_[i].current, &r);
    optimized.Encode(samples_[i].current, &o);
    for (std::size_t k = 0; k < kAttention; ++k) {
      ASSERT_NEAR(o.query[k], r.query[k], 1e-5F + 1e-5F * std::fabs(r.query[k])) << i << " " << k;
      ASSERT_NEAR(o.value[k], r.value[k], 1e-5F + 1e-5F * std::fabs(r.value[k])) << i << " " << k;
    }
    const float a_ref = reference.Infer(samples_[i].current, samples_[i].previous);
    const float a_opt = optimized.Infer(samples_[i].current, samples_[i].previous);
    EXPECT_NEAR(a_opt, a_ref, 1e-6F)
        << "case " << i << " kernel " << KernelName(optimized.kernel());
  }
}

TEST_F(EngineTest, EngineMatchesTheTracedReference) {
  const FloatEngine engine(*weights_, KernelKind::kReference);
  TokenTrace current;
  TokenTrace previous;
  DecisionTrace decision;
  ReferenceEncode(*weights_, samples_[3].current, &current);
  ReferenceEncode(*weights_, samples_[3].previous, &previous);
  ReferenceDecide(*weights_, current, previous, &decision);
  EXPECT_EQ(engine.Infer(samples_[3].current, samples_[3].previous), decision.a);
  EXPECT_GT(decision.a, 0.0F);
  EXPECT_LT(decision.a, 1.0F);
}

TEST_F(EngineTest, CachedPreviousFeaturesGiveTheSameResult) {
  // The adapter encodes each token once and reuses it as the next update's previous token.
  const FloatEngine engine(*weights_, KernelKind::kOptimized);
  FloatTokenFeatures previous;
  engine.Encode(samples_[0].current, &previous);
  for (std::size_t i = 1; i < 10; ++i) {
    FloatTokenFeatures current;
    engine.Encode(samples_[i].current, &current);
    EXPECT_EQ(engine.Decide(current, previous),
              engine.Infer(samples_[i].current, samples_[i - 1].current));
    previous = current;
  }
}

TEST_F(EngineTest, FixedKernelsAreBitIdentical) {
  Result<std::unique_ptr<QuantNetwork>> q = QuantizeNetwork(*weights_);
  ASSERT_TRUE(q.ok()) << q.error().message;
  const FixedEngine reference(**q, KernelKind::kReference);
  const FixedEngine optimized(**q, KernelKind::kOptimized);
  for (const TokenPair& s : samples_) {
    FixedTokenFeatures r;
    FixedTokenFeatures o;
    reference.Encode(s.current, &r);
    optimized.Encode(s.current, &o);
    EXPECT_EQ(r.query, o.query);
    EXPECT_EQ(r.key, o.key);
    EXPECT_EQ(r.value, o.value);
    EXPECT_EQ(reference.InferQ15(s.current, s.previous), optimized.InferQ15(s.current, s.previous));
  }
}

TEST_F(EngineTest, FixedPointTracksTheFloatReference) {
  Result<std::unique_ptr<QuantNetwork>> q = QuantizeNetwork(*weights_);
  ASSERT_TRUE(q.ok()) << q.error().message;
  const FixedEngine fixed(**q, KernelKind::kOptimized);
  const FloatEngine reference(*weights_, KernelKind::kReference);
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const float a = reference.Infer(samples_[i].current, samples_[i].previous);
    FixedTokenFeatures c;
    FixedTokenFeatures p;
    fixed.Encode(samples_[i].current, &c);
    fixed.Encode(samples_[i].previous, &p);
    EXPECT_NEAR(fixed.Decide(c, p), a, 2e-3F) << "case " << i;
  }
}

TEST_F(EngineTest, QuantizeNeedsCalibration) {
  weights_->metadata.activation_scales = {};
  Result<std::unique_ptr<QuantNetwork>> q = QuantizeNetwork(*weights_);
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.error().message.find("activation scales"), std::string::npos);
}

TEST(RequantizeTest, MultiplierDecomposition) {
  QuantMultiplier m;
  ASSERT_TRUE(QuantizeMultiplier(0.75, &m));
  EXPECT_EQ(m.multiplier, 3 << 29);
  EXPECT_EQ(m.shift, 0);
  ASSERT_TRUE(QuantizeMultiplier(std::ldexp(1.0, -15), &m));
  EXPECT_EQ(m.multiplier, 1 << 30);
  EXPECT_EQ(m.shift, -14);
  EXPECT_FALSE(QuantizeMultiplier(0.0, &m));
  EXPECT_FALSE(QuantizeMultiplier(-1.0, &m));
  EXPECT_FALSE(QuantizeMultiplier(std::ldexp(1.0, 40), &m));
  EXPECT_FALSE(QuantizeMultiplier(NAN, &m));
}

TEST(RequantizeTest, RoundsHalfAwayFromZeroAndSaturates) {
  QuantMultiplier half;
  ASSERT_TRUE(QuantizeMultiplier(0.5, &half));
  EXPECT_EQ(Requantize(3, half), 2);    // 1.5 -> 2
  EXPECT_EQ(Requantize(-3, half), -2);  // -1.5 -> -2
  EXPECT_EQ(Requantize(5, half), 3);
  EXPECT_EQ(Requantize(4, half), 2);
  QuantMultiplier big;
  ASSERT_TRUE(QuantizeMultiplier(1000.0, &big));
  EXPECT_EQ(Requantize(std::int64_t{1} << 40, big), 2147483647);
  EXPECT_EQ(Requantize(-(std::int64_t{1} << 40), big), -2147483647 - 1);
  std::mt19937 prng(42);
  std::uniform_int_distribution<std::int64_t> acc(-(std::int64_t{1} << 36), std::int64_t{1} << 36);
  std::uniform_real_distribution<double> mult(1e-6, 1e-2);
  for (int i = 0; i < 1000; ++i) {
    const double m = mult(prng);
    QuantMultiplier q;
    ASSERT_TRUE(QuantizeMultiplier(m, &q));
    const std::int64_t a = acc(prng);
    EXPECT_NEAR(Requantize(a, q), static_cast<double>(a) * m,
                0.5 + std::fabs(static_cast<double>(a) * m) * 1e-9);
  }
}

TEST(RequantizeTest, FastAndWidePathsAgree) {
  // Accumulators just inside and outside int32 take different paths to the same rounding.
  std::mt19937 prng(42);
  std::uniform_real_distribution<double> mult(1e-9, 4.0);
  for (int i = 0; i < 2000; ++i) {
    QuantMultiplier q;
    ASSERT_TRUE(QuantizeMultiplier(mult(prng), &q));
    const std::int64_t inside = 2147483647 - i;
    const std::int64_t outside = 2147483648LL + i;
    const double m = std::ldexp(static_cast<double>(q.multiplier), q.shift - 31);
    EXPECT_NEAR(Requantize(inside, q),
                std::min(std::round(static_cast<double>(inside) * m), 2147483647.0), 1.0);
    EXPECT_NEAR(Requantize(-inside, q),
                std::max(std::round(-static_cast<double>(inside) * m), -2147483648.0), 1.0);
    EXPECT_GE(Requantize(outside, q), Requantize(inside, q));
  }
}

TEST(SigmoidTableTest, MatchesTheSigmoidWithinOneAndAHalfLsb) {
  for (std::int32_t z = -8 * 4096; z <= 8 * 4096; z += 7) {
    const double expected = 32768.0 / (1.0 + std::exp(-z / 4096.0));
    EXPECT_NEAR(SigmoidQ15(z), expected, 1.5) << z;  // table + interpolation + rounding
  }
  EXPECT_EQ(SigmoidQ15(0), 16384);
  EXPECT_EQ(SigmoidQ15(1 << 30), kSigmoidTableQ15[512]);
  EXPECT_EQ(SigmoidQ15(-(1 << 30)), kSigmoidTableQ15[0]);
}

TEST(QuantizeInputTest, RoundsAndSaturates) {
  EXPECT_EQ(QuantizeInput(1.5F, 1.0F), 2);
  EXPECT_EQ(QuantizeInput(-1.5F, 1.0F), -2);
  EXPECT_EQ(QuantizeInput(1e9F, 1.0F), kInputMax);
  EXPECT_EQ(QuantizeInput(-1e9F, 1.0F), -kInputMax);
  EXPECT_EQ(QuantizeInput(NAN, 1.0F), 0);
  EXPECT_EQ(QuantizeInput(INFINITY, 1.0F), kInputMax);
}

std::array<Pose2D, kParticles> Cloud(std::mt19937& prng, const Pose2D& centre, double sigma) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::array<Pose2D, kParticles> cloud;
  for (Pose2D& p : cloud) {
    p = {centre.x_m + sigma * unit(prng), centre.y_m + sigma * unit(prng),
         centre.yaw_rad + 0.02 * unit(prng)};
  }
  return cloud;
}

TEST(NormalizeTest, IsRelativeToTheMotionCentroidAndInTheHeadingFrame) {
  std::mt19937 prng(42);
  const std::array<Pose2D, kParticles> motion = Cloud(prng, {0.0, 0.0, 0.0}, 0.1);
  std::array<Pose2D, kParticles> matched = motion;
  for (Pose2D& p : matched) p.x_m += 0.05;
  const TokenInput base = BuildToken(motion, matched, 10.0F);
  // The same clouds moved and turned in the world give the same token.
  const Pose2D world{12.0, -7.0, 2.0};
  std::array<Pose2D, kParticles> motion_w;
  std::array<Pose2D, kParticles> matched_w;
  for (std::size_t i = 0; i < kParticles; ++i) {
    motion_w[i] = Compose(world, motion[i]);
    matched_w[i] = Compose(world, matched[i]);
  }
  const TokenInput moved = BuildToken(motion_w, matched_w, 10.0F);
  for (std::size_t k = 0; k < kTokenInputs; ++k)
    EXPECT_NEAR(moved.values[k], base.values[k], 1e-4F);
  // The p_u points (odd) have zero mean; p_z points sit 0.05 m × 10 ahead on average.
  double mean_ux = 0.0;
  double mean_zx = 0.0;
  for (std::size_t i = 0; i < kParticles; ++i) {
    mean_zx += static_cast<double>(base.values[4 * i]);
    mean_ux += static_cast<double>(base.values[4 * i + 2]);
  }
  EXPECT_NEAR(mean_ux / kParticles, 0.0, 1e-6);
  EXPECT_NEAR(mean_zx / kParticles, 0.5, 0.05);
  // Point order: point 2i = p_z of particle i, point 2i + 1 = p_u of particle i.
  EXPECT_NEAR(base.values[0] - base.values[2], 0.5F, 0.05F);
}

TEST(NormalizeTest, HeadingIsTheCircularMeanAcrossTheWrap) {
  std::array<Pose2D, kParticles> motion{};
  for (std::size_t i = 0; i < kParticles; ++i) {
    motion[i] = {0.1 * static_cast<double>(i % 2), 0.0,
                 (i % 2 == 0 ? 1.0 : -1.0) * (std::numbers::pi - 0.01)};
  }
  // Heading ≈ π: world +x becomes -x in the heading frame.
  const TokenInput token = BuildToken(motion, motion, 1.0F);
  EXPECT_NEAR(token.values[2], 0.05F, 1e-3F);   // particle 0's p_u at x = 0, centroid 0.05
  EXPECT_NEAR(token.values[6], -0.05F, 1e-3F);  // particle 1's p_u at x = 0.1
}

}  // namespace
}  // namespace doa::nn
