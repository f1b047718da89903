// The network's input normalisation, defined once: the engine's adapter and the trainer both call
// BuildToken, and the weights file records which normalisation and scale it was trained with.
//
// Per token = per filter update, using only that update's clouds:
//   g_u     = centroid (x, y) of p_u (the particles after the motion model, design step 1)
//   heading = circular mean of the p_u yaws, atan2(Σ sin θ_i, Σ cos θ_i)
//   point   = R(−heading) · (p − g_u) · scale, for p_z and p_u of every particle
// Normalisation 1 (fixed scale): scale = input_scale_per_m.
// Normalisation 2 (cloud scale): scale = min(input_scale_per_m, 1 / s_u), s_u = RMS distance of
//   p_u from g_u, and every value clamped to ±kMaxCloudScaledValue. The token no longer says how
//   big the cloud is, only its shape and where p_z lies relative to it, so a cloud spread by 1 m
//   between updates (Intel's update spacing) looks like one spread by 5 cm (the training
//   spacing). input_scale_per_m is then the largest scale: a cloud tighter than 1/scale is not
//   magnified further (the first update of a run, when the particles coincide).
//   Why: nn/train/README.md "Cloud-scale normalisation" — the clouds of the real logs are 4–20×
//   wider than the simulator's, and with a fixed scale a wide cloud reads as a corridor.
// Normalisation 3 (minor-axis scale): as 2, but s = the RMS spread of p_u along its *narrowest*
//   direction (sqrt of the smaller eigenvalue of its 2×2 position covariance). A round cloud
//   then spans a few units, a cloud on a line (a corridor's free direction, axis ratio 0.005 in
//   the simulator's featureless corridor against 0.24–0.82 in the office and 0.34–0.58 on the
//   real logs, tools/offline/cloud-stats) spans the clamp: the token's size says how elongated
//   the cloud is, which does not depend on the update spacing or the odometry's noise level.
//   Why: the fixed-scale agents separate the scenes by cloud size, which does not transfer to
//   Intel; the cloud-scale agents lost that cue and did not learn the shape (nn/train/README.md).
// Because a token depends only on its own update, the previous token's features are exactly
// what the engine computed one update earlier, so they are cached instead of recomputed.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "common/pose2d.h"
#include "common/result.h"
#include "nn/doa_network.h"

namespace doa::nn {

inline constexpr std::uint32_t kFixedScaleNormalization = 1;
inline constexpr std::uint32_t kCloudScaleNormalization = 2;
inline constexpr std::uint32_t kMinorAxisScaleNormalization = 3;
// Default fixed input scale: 0.1 m (a typical cloud spread or p_z–p_u offset) becomes 1.0.
inline constexpr float kDefaultInputScalePerM = 10.0F;
// Default largest scale of the cloud-scale normalisation: clouds tighter than 1 mm RMS.
inline constexpr float kDefaultCloudScaleMaxPerM = 1000.0F;
// p_u points are within sqrt(30) ≈ 5.5 RMS units by construction; a p_z far outside the cloud
// is clamped so one wild match cannot dominate the fixed-point input range.
inline constexpr float kMaxCloudScaledValue = 16.0F;

struct InputNormalization {
  std::uint32_t id = kFixedScaleNormalization;
  float scale_per_m = kDefaultInputScalePerM;
};

// "fixed-scale" / "cloud-scale" / "minor-axis-scale" (the names the trainer's --normalization
// takes).
std::string_view NormalizationName(std::uint32_t id);
Result<std::uint32_t> ParseNormalizationName(std::string_view name);
// An error naming the field when the id is unknown or the scale is not a positive number.
Status ValidateNormalization(const InputNormalization& normalization);

// Builds one token from the particle clouds of one update: motion_poses = p_u, matched_poses
// = p_z, particle i in both. No allocation; yaw of matched_poses is not used.
TokenInput BuildToken(std::span<const Pose2D, kParticles> motion_poses,
                      std::span<const Pose2D, kParticles> matched_poses,
                      const InputNormalization& normalization);
// Normalisation 1 with the given scale.
TokenInput BuildToken(std::span<const Pose2D, kParticles> motion_poses,
                      std::span<const Pose2D, kParticles> matched_poses, float input_scale_per_m);

}  // namespace doa::nn
