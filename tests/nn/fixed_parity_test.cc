// Fixed point against the float reference where its error is largest (issue 6): a network with
// the gain of a trained one — its logit spans units, not hundredths as torch's initialisation
// gives, so a is sensitive to every layer's rounding — evaluated beyond the calibration's input
// range, and the shipped trained agent on filter-like particle clouds. With int8 weights the
// first case was 7.6e-3 from float and the trained agent 6.1e-3; the budget is 2e-3 on a.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "common/pose2d.h"
#include "common/source_paths.h"
#include "nn/engine/calibrate.h"
#include "nn/engine/fixed_engine.h"
#include "nn/engine/float_engine.h"
#include "nn/engine/float_reference.h"
#include "nn/engine/normalize.h"
#include "nn/engine/quantize.h"
#include "nn/weights/network_file.h"
#include "tests/nn/test_support.h"

namespace doa::nn {
namespace {

constexpr double kFixedBudget = 2e-3;  // |a_fixed − a_float|

struct Parity {
  double max_abs_error = 0.0;
  std::size_t worst_state = 0;
  double min_a = 1.0;
  double max_a = 0.0;
};

// Every state's error is checked, the worst one printed.
Parity ExpectParity(const NetworkWeights& weights, const std::vector<TokenPair>& states,
                    const char* what) {
  Parity p;
  Result<std::unique_ptr<QuantNetwork>> q = QuantizeNetwork(weights);
  EXPECT_TRUE(q.ok()) << q.error().message;
  if (!q.ok()) return p;
  const FixedEngine fixed(**q, KernelKind::kOptimized);
  const FloatEngine reference(weights, KernelKind::kReference);
  for (std::size_t i = 0; i < states.size(); ++i) {
    const double a = reference.Infer(states[i].current, states[i].previous);
    const double a_fixed = fixed.InferQ15(states[i].current, states[i].previous) / 32768.0;
    EXPECT_NEAR(a_fixed, a, kFixedBudget) << what << " state " << i;
    p.min_a = std::min(p.min_a, a);
    p.max_a = std::max(p.max_a, a);
    if (std::fabs(a_fixed - a) > p.max_abs_error) {
      p.max_abs_error = std::fabs(a_fixed - a);
      p.worst_state = i;
    }
  }
  std::printf(
      "%s: max |a_fixed - a_float| = %.3g (state %zu of %zu, budget %.0e), a in [%.3f, %.3f]\n",
      what, p.max_abs_error, p.worst_state, states.size(), kFixedBudget, p.min_a, p.max_a);
  return p;
}

TEST(FixedParityTest, HighGainNetworkBeyondTheCalibrationRange) {
  std::mt19937 prng(42);
  const std::vector<TokenPair> calibration = testing::RandomTokenPairs(prng, 64);  // |x| ≤ 3
  std::unique_ptr<NetworkWeights> weights = testing::RandomNetwork(prng, calibration);
  // Twice torch's initialisation in every inference layer (not the critic): a trained network's
  // gain, with a across (0.5, 0.9) instead of a constant 0.47.
  for (std::size_t l = 0; l <= 10; ++l) {
    for (float& w : Layer(*weights, l).weight) w *= 2.0F;
  }
  CalibrateActivationScales(calibration, weights.get());
  // Held-out states up to 1.8 times the calibration's largest input (headroom 2).
  std::uniform_real_distribution<float> magnitude(1.0F, 5.5F);
  std::vector<TokenPair> states(200);
  for (TokenPair& s : states) {
    const float m = magnitude(prng);
    s.current = testing::RandomTokenInput(prng, m);
    s.previous = testing::RandomTokenInput(prng, m);
  }
  const Parity p = ExpectParity(*weights, states, "gain-2 network");
  EXPECT_GT(p.max_a - p.min_a, 0.25) << "the network must be sensitive for this test to mean much";
}

// A token whose features span ranges 50× apart: particle offsets from the centroid up to 11
// (scaled) along the heading (the retrained agent's recorded states reach 11.8) but 0.22
// across it, and p_z a small shift of p_u. The one per-tensor input scale is set by the
// along-heading features, so the across-heading ones keep only ~10 bits at int16.
TokenInput ElongatedCloudToken(std::mt19937& prng) {
  std::uniform_real_distribution<float> along(-11.0F, 11.0F);
  std::uniform_real_distribution<float> across(-0.22F, 0.22F);
  std::uniform_real_distribution<float> shift(-0.3F, 0.3F);
  TokenInput token;
  for (std::size_t i = 0; i < kParticles; ++i) {
    const float u_x = along(prng);
    const float u_y = across(prng);
    token.values[4 * i] = u_x + shift(prng);             // p_z x
    token.values[4 * i + 1] = u_y + 0.1F * shift(prng);  // p_z y
    token.values[4 * i + 2] = u_x;                       // p_u x
    token.values[4 * i + 3] = u_y;                       // p_u y
  }
  return token;
}

// The retrained agent's miss (3.99e-3, nn/README.md): one per-tensor int16 input scale for
// features of very different ranges made the input rounding the dominant error on a. Gain-2
// network whose pair layer weights the narrow across-heading features 40× and the wide ones ½×
// (a trained pair layer balances its inputs the same way), calibrated and evaluated on the
// same distribution (no extrapolation). int16 inputs at s_input (the engine before): 2.59e-3,
// fails; int32 inputs at s_input · 2^-8: 1.49e-3.
TEST(FixedParityTest, InputFeaturesWithDifferentRanges) {
  std::mt19937 prng(42);
  std::vector<TokenPair> calibration(64);
  for (TokenPair& s : calibration) {
    s.previous = ElongatedCloudToken(prng);
    s.current = ElongatedCloudToken(prng);
  }
  std::unique_ptr<NetworkWeights> weights = testing::RandomNetwork(prng, calibration);
  for (std::size_t l = 0; l <= 10; ++l) {
    for (float& w : Layer(*weights, l).weight) w *= 2.0F;
  }
  for (std::size_t j = 0; j < kPoints; ++j) {
    weights->pair.weight[2 * j] *= 0.5F;
    weights->pair.weight[2 * j + 1] *= 40.0F;
  }
  CalibrateActivationScales(calibration, weights.get());
  std::vector<TokenPair> states(200);
  for (TokenPair& s : states) {
    s.previous = ElongatedCloudToken(prng);
    s.current = ElongatedCloudToken(prng);
  }
  const Parity p = ExpectParity(*weights, states, "different input ranges");
  EXPECT_GT(p.max_a - p.min_a, 0.25) << "the network must be sensitive for this test to mean much";
}

// One update's clouds as the filter produces them, in the robot frame: p_u spread along the
// heading up to 10× more than across it, p_z = p_u + a shift + per-particle noise (ranges of
// the retrained agent's 600 recorded states, build/s12/train-shipped/final/states.bin: spread
// std along 0.03 m median / 0.45 m max, across 0.01 / 0.05 m; p_z − p_u mean along ≤ 0.15 m,
// across ≤ 0.04 m; noise std along 0.03 / 0.1 m). The session-9 generator drew isotropic
// clouds with lateral shifts up to 0.15 m: the retrained agent never saw those, its calibrated
// neck/attention ranges overflow by up to 1.4× there, and no engine can match float then.
TokenInput FilterLikeToken(std::mt19937& prng, const InputNormalization& normalization) {
  std::uniform_real_distribution<double> position(-20.0, 20.0);
  std::uniform_real_distribution<double> angle(-3.1, 3.1);
  std::uniform_real_distribution<double> along_spread(0.002, 0.3);
  std::uniform_real_distribution<double> across_ratio(0.1, 1.0);
  std::uniform_real_distribution<double> along_shift(-0.15, 0.15);
  std::uniform_real_distribution<double> across_shift(-0.04, 0.04);
  std::uniform_real_distribution<double> noise(0.002, 0.08);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Pose2D robot{position(prng), position(prng), angle(prng)};
  const double sigma_along = along_spread(prng);
  const double sigma_across = std::min(sigma_along * across_ratio(prng), 0.04);
  const double shift_along = along_shift(prng);
  const double shift_across = across_shift(prng);
  const double sigma_z = noise(prng);
  const double c = std::cos(robot.yaw_rad);
  const double s = std::sin(robot.yaw_rad);
  const auto at = [&](double along, double across, double yaw) {
    return Pose2D{robot.x_m + c * along - s * across, robot.y_m + s * along + c * across, yaw};
  };
  std::array<Pose2D, kParticles> motion;
  std::array<Pose2D, kParticles> matched;
  for (std::size_t i = 0; i < kParticles; ++i) {
    const double along = sigma_along * unit(prng);
    const double across = sigma_across * unit(prng);
    const double yaw = robot.yaw_rad + 0.02 * unit(prng);
    motion[i] = at(along, across, yaw);
    matched[i] = at(along + shift_along + sigma_z * unit(prng),
                    across + shift_across + 0.3 * sigma_z * unit(prng), yaw);
  }
  return BuildToken(motion, matched, normalization);
}

// The largest share of its int16 range any activation of the float reference uses on s (> 1:
// the fixed engine saturates there, a calibration miss no arithmetic can undo).
float RangeUse(const NetworkWeights& w, const TokenPair& s) {
  std::array<float, kActivationCount> max_abs{};
  TrackActivationMaxAbs(w, s, &max_abs);
  float use = 0.0F;
  for (std::size_t i = 0; i < max_abs.size(); ++i) {
    use = std::max(use, max_abs[i] / (32767.0F * w.metadata.activation_scales[i]));
  }
  return use;
}

TEST(FixedParityTest, ShippedAgentOnFilterLikeClouds) {
  // The shipped model is what `engine = "fixed"` loads on the robot: a missing file or one
  // without activation scales is a broken robot, so it fails here (issue 23), never skips.
  const std::string path = std::string(SourceDirectory()) + "/nn/models/doa-agent.doaw";
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing: the package ships it";
  Result<std::unique_ptr<NetworkWeights>> weights = ReadNetworkFile(path);
  ASSERT_TRUE(weights.ok()) << weights.error().message;
  ASSERT_TRUE(IsCalibrated((*weights)->metadata))
      << path << " has no activation scales: the fixed-point engine cannot run it";
  // The clouds normalised as the agent was trained (the file says how).
  const InputNormalization normalization{(*weights)->metadata.normalization_id,
                                         (*weights)->metadata.input_scale_per_m};
  std::mt19937 prng(42);
  std::vector<TokenPair> states;
  int outside = 0;
  for (int tries = 0; tries < 3000 && states.size() < 300; ++tries) {
    TokenPair s;
    s.previous = FilterLikeToken(prng, normalization);
    s.current = FilterLikeToken(prng, normalization);
    if (RangeUse(**weights, s) <= 1.0F) {
      states.push_back(s);
    } else {
      ++outside;
    }
  }
  std::printf("shipped agent: %d filter-like states outside its calibrated ranges skipped\n",
              outside);
  ASSERT_EQ(states.size(), 300U) << "the calibration covers too few filter-like states";
  ExpectParity(**weights, states, "shipped agent");
}

// The int32 accumulator cannot overflow for any int16 input: |q_b| + 32767·Σ|q_w| fits, per
// channel; and the weights keep far more than int8's 7 bits.
template <int kIn, int kOut>
void ExpectBoundedAndFine(const QuantLinear<kIn, kOut>& layer, const char* name) {
  int finest_channel_bits = 0;
  for (int o = 0; o < kOut; ++o) {
    std::int64_t bound = std::abs(std::int64_t{layer.bias[static_cast<std::size_t>(o)]});
    int max_abs = 0;
    for (int i = 0; i < kIn; ++i) {
      const int w = layer.weight[static_cast<std::size_t>(o * kIn + i)];
      bound += std::int64_t{std::abs(w)} * 32767;
      max_abs = std::max(max_abs, std::abs(w));
    }
    EXPECT_LE(bound, 2147483647) << name << " channel " << o;
    if (max_abs > 0)
      finest_channel_bits =
          std::max(finest_channel_bits,
                   static_cast<int>(std::bit_width(static_cast<unsigned>(max_abs))) - 1);
  }
  EXPECT_GE(finest_channel_bits, 9) << name;
}

TEST(FixedParityTest, AccumulatorsAreBoundedAndWeightsFine) {
  std::mt19937 prng(42);
  const std::vector<TokenPair> calibration = testing::RandomTokenPairs(prng, 16);
  std::unique_ptr<NetworkWeights> weights = testing::RandomNetwork(prng, calibration);
  Result<std::unique_ptr<QuantNetwork>> q = QuantizeNetwork(*weights);
  ASSERT_TRUE(q.ok()) << q.error().message;
  const QuantNetwork& n = **q;
  ExpectBoundedAndFine(n.pair, "pair");
  ExpectBoundedAndFine(n.fc1, "fc1");
  ExpectBoundedAndFine(n.fc2, "fc2");
  ExpectBoundedAndFine(n.neck1, "neck1");
  ExpectBoundedAndFine(n.neck2, "neck2");
  ExpectBoundedAndFine(n.query, "attn.q");
  ExpectBoundedAndFine(n.key, "attn.k");
  ExpectBoundedAndFine(n.value, "attn.v");
  ExpectBoundedAndFine(n.attention_out, "attn.out");
  ExpectBoundedAndFine(n.pol1, "pol1");
  ExpectBoundedAndFine(n.pol2, "pol2");
}

TEST(FixedParityTest, ALargeBiasCoarsensItsChannelInsteadOfOverflowing) {
  std::mt19937 prng(42);
  const std::vector<TokenPair> calibration = testing::RandomTokenPairs(prng, 16);
  std::unique_ptr<NetworkWeights> weights = testing::RandomNetwork(prng, calibration);
  weights->fc1.bias[3] = 1e4F;  // 1e4 / s_in alone is far beyond int32 at the calibrated scale
  Result<std::unique_ptr<QuantNetwork>> q = QuantizeNetwork(*weights);
  ASSERT_TRUE(q.ok()) << q.error().message;
  ExpectBoundedAndFine((*q)->fc1, "fc1");
  // Saturated inputs of either sign reach the bound and still give a finite, valid a.
  const FixedEngine engine(**q, KernelKind::kReference);
  TokenPair extreme;
  for (std::size_t i = 0; i < extreme.current.values.size(); ++i) {
    extreme.current.values[i] = i % 2 == 0 ? 1e9F : -1e9F;
    extreme.previous.values[i] = -extreme.current.values[i];
  }
  const std::int32_t a = engine.InferQ15(extreme.current, extreme.previous);
  EXPECT_GE(a, 0);
  EXPECT_LE(a, 32768);
}

TEST(FixedParityTest, AnUnrepresentableRescaleIsAnErrorNamingTheLayer) {
  std::mt19937 prng(42);
  const std::vector<TokenPair> calibration = testing::RandomTokenPairs(prng, 16);
  std::unique_ptr<NetworkWeights> weights = testing::RandomNetwork(prng, calibration);
  // fc2's output scale so small that s_in·s_w / s_out exceeds 2^30.
  weights->metadata.activation_scales[static_cast<std::size_t>(Activation::kFc2Out)] = 1e-30F;
  Result<std::unique_ptr<QuantNetwork>> q = QuantizeNetwork(*weights);
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.error().message.find("fc2"), std::string::npos) << q.error().message;
}

}  // namespace
}  // namespace doa::nn
