// The `network` DegeneracySource on the golden generator's random weights (no trained weights
// needed): the tokens it builds, the cached previous update, reset, and its configuration errors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nn/engine/normalize.h"
#include "nn/factor_source/network_source.h"
#include "nn/weights/network_file.h"
#include "tests/nn/test_support.h"

namespace doa::nn {
namespace {

// Filter-like clouds: p_u around a pose, p_z shifted along x (a corridor-like pull).
std::vector<slam::ParticleRecord> Particles(std::mt19937& prng, const Pose2D& pose, double shift,
                                            std::size_t count = kParticles) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<slam::ParticleRecord> records(count);
  for (slam::ParticleRecord& r : records) {
    r.motion_pose = {pose.x_m + 0.1 * unit(prng), pose.y_m + 0.1 * unit(prng),
                     pose.yaw_rad + 0.02 * unit(prng)};
    r.matched_pose = {r.motion_pose.x_m + shift + 0.02 * unit(prng),
                      r.motion_pose.y_m + 0.02 * unit(prng), r.motion_pose.yaw_rad};
  }
  return records;
}

slam::UpdateRecord Update(const std::vector<slam::ParticleRecord>& particles) {
  slam::UpdateRecord update;
  update.particles = particles;
  return update;
}

TokenInput TokenOf(const std::vector<slam::ParticleRecord>& particles) {
  std::array<Pose2D, kParticles> motion;
  std::array<Pose2D, kParticles> matched;
  for (std::size_t i = 0; i < kParticles; ++i) {
    motion[i] = particles[i].motion_pose;
    matched[i] = particles[i].matched_pose;
  }
  return BuildToken(motion, matched, kDefaultInputScalePerM);
}

class NetworkSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Result<std::unique_ptr<NetworkWeights>> w = ReadNetworkFile(weights_path_);
    ASSERT_TRUE(w.ok()) << w.error().message;
    weights_ = std::move(*w);
  }
  const std::string weights_path_ = testing::GoldenDir() + "/golden.doaw";
  std::unique_ptr<NetworkWeights> weights_;
};

TEST_F(NetworkSourceTest, UsesTheCurrentAndThePreviousUpdate) {
  Result<std::unique_ptr<NetworkSource>> source =
      NetworkSource::Create({weights_path_, EngineKind::kFloat, KernelKind::kOptimized});
  ASSERT_TRUE(source.ok()) << source.error().message;
  const FloatEngine engine(*weights_, KernelKind::kOptimized);
  std::mt19937 prng(42);
  const auto first = Particles(prng, {1.0, 2.0, 0.3}, 0.0);
  const auto second = Particles(prng, {1.5, 2.1, 0.3}, 0.2);
  const double a1 = (*source)->FactorFor(Update(first));
  EXPECT_EQ(a1, engine.Infer(TokenOf(first), TokenOf(first)));  // no previous: itself
  const double a2 = (*source)->FactorFor(Update(second));
  EXPECT_EQ(a2, engine.Infer(TokenOf(second), TokenOf(first)));
  EXPECT_GT(a2, 0.0);
  EXPECT_LT(a2, 1.0);
  (*source)->Reset();
  EXPECT_EQ((*source)->FactorFor(Update(second)), engine.Infer(TokenOf(second), TokenOf(second)));
  EXPECT_EQ((*source)->Name(), "network");
}

TEST_F(NetworkSourceTest, FixedEngineAgreesWithFloat) {
  Result<std::unique_ptr<NetworkSource>> fixed =
      NetworkSource::FromWeights(*weights_, EngineKind::kFixed, KernelKind::kOptimized);
  Result<std::unique_ptr<NetworkSource>> flt =
      NetworkSource::FromWeights(*weights_, EngineKind::kFloat, KernelKind::kOptimized);
  ASSERT_TRUE(fixed.ok()) << fixed.error().message;
  ASSERT_TRUE(flt.ok()) << flt.error().message;
  EXPECT_EQ((*fixed)->Name(), "network-fixed");
  std::mt19937 prng(42);
  for (int i = 0; i < 20; ++i) {
    const auto particles = Particles(prng, {0.3 * i, 0.0, 0.1 * i}, 0.02 * i);
    EXPECT_NEAR((*fixed)->FactorFor(Update(particles)), (*flt)->FactorFor(Update(particles)), 2e-3)
        << "update " << i;
  }
}

TEST_F(NetworkSourceTest, FollowsTheNormalisationOfItsWeights) {
  std::mt19937 prng(5);
  const auto narrow = Particles(prng, {1.0, 2.0, 0.3}, 0.05);
  auto wide = narrow;  // the same clouds 10x larger about (1, 2): Intel-like spread
  for (slam::ParticleRecord& r : wide) {
    for (Pose2D* p : {&r.motion_pose, &r.matched_pose}) {
      p->x_m = 1.0 + 10.0 * (p->x_m - 1.0);
      p->y_m = 2.0 + 10.0 * (p->y_m - 2.0);
    }
  }
  auto factor = [&](const std::vector<slam::ParticleRecord>& particles) {
    Result<std::unique_ptr<NetworkSource>> source =
        NetworkSource::FromWeights(*weights_, EngineKind::kFloat, KernelKind::kOptimized);
    EXPECT_TRUE(source.ok()) << source.error().message;
    return source ? (*source)->FactorFor(Update(particles)) : -1.0;
  };
  EXPECT_GT(std::fabs(factor(wide) - factor(narrow)), 1e-3);  // fixed scale: size matters
  weights_->metadata.normalization_id = kCloudScaleNormalization;
  weights_->metadata.input_scale_per_m = kDefaultCloudScaleMaxPerM;
  EXPECT_NEAR(factor(wide), factor(narrow), 1e-6);  // cloud scale: only the shape
  weights_->metadata.normalization_id = 7;
  Result<std::unique_ptr<NetworkSource>> unknown =
      NetworkSource::FromWeights(*weights_, EngineKind::kFloat, KernelKind::kOptimized);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("normalization_id 7"), std::string::npos);
}

TEST_F(NetworkSourceTest, WrongParticleCountGivesZeroAndIsCounted) {
  Result<std::unique_ptr<NetworkSource>> source =
      NetworkSource::FromWeights(*weights_, EngineKind::kFloat, KernelKind::kReference);
  ASSERT_TRUE(source.ok());
  std::mt19937 prng(42);
  const auto particles = Particles(prng, {}, 0.1, 29);
  EXPECT_EQ((*source)->FactorFor(Update(particles)), 0.0);
  EXPECT_EQ((*source)->wrong_particle_count_updates(), 1U);
  EXPECT_TRUE(CheckNetworkParticleCount(30).ok());
  const Status wrong = CheckNetworkParticleCount(100);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message.find("needs 30 particles"), std::string::npos);
}

TEST_F(NetworkSourceTest, ConfigurationErrors) {
  Result<std::unique_ptr<NetworkSource>> none = NetworkSource::Create({});
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("--weights"), std::string::npos);
  Result<std::unique_ptr<NetworkSource>> missing =
      NetworkSource::Create({"/nonexistent/x.doaw", EngineKind::kFloat, KernelKind::kOptimized});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/x.doaw"), std::string::npos);
  weights_->metadata.activation_scales = {};
  Result<std::unique_ptr<NetworkSource>> uncalibrated =
      NetworkSource::FromWeights(*weights_, EngineKind::kFixed, KernelKind::kOptimized);
  ASSERT_FALSE(uncalibrated.ok());
  EXPECT_FALSE(ParseEngineKind("double").ok());
  EXPECT_EQ(*ParseEngineKind("fixed"), EngineKind::kFixed);
}

TEST_F(NetworkSourceTest, RegistersForDoaOffline) {
  const std::vector<slam::DegeneracySourceEntry> entries = NetworkDegeneracySources();
  ASSERT_EQ(entries.size(), 2U);
  slam::DegeneracySourceOptions options;
  options.weights_path = weights_path_;
  for (const slam::DegeneracySourceEntry& entry : entries) {
    Result<std::unique_ptr<slam::DegeneracySource>> source = entry.make(options);
    ASSERT_TRUE(source.ok()) << source.error().message;
    EXPECT_EQ((*source)->Name(), entry.name);
    EXPECT_FALSE(entry.needs_hessian);
  }
}

}  // namespace
}  // namespace doa::nn
