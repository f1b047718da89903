// The network's input normalisation, defined once: the engine's adapter and the trainer both call
// BuildToken, and the weights file records kNormalizationId and the scale it was trained with.
//
// Normalisation 1 (per token = per filter update, using only that update's clouds):
//   g_u     = centroid (x, y) of p_u (the particles after the motion model, design step 1)
//   heading = circular mean of the p_u yaws, atan2(Σ sin θ_i, Σ cos θ_i)
//   point   = R(−heading) · (p − g_u) · input_scale_per_m, for p_z and p_u of every particle
// Because a token depends only on its own update, the previous token's features are exactly
// what the engine computed one update earlier, so they are cached instead of recomputed.
#pragma once

#include <cstdint>
#include <span>

#include "common/pose2d.h"
#include "nn/doa_network.h"

namespace doa::nn {

inline constexpr std::uint32_t kNormalizationId = 1;
// Default input scale: 0.1 m (a typical cloud spread or p_z–p_u offset) becomes 1.0.
inline constexpr float kDefaultInputScalePerM = 10.0F;

// Builds one token from the particle clouds of one update: motion_poses = p_u, matched_poses
// = p_z, particle i in both. No allocation; yaw of matched_poses is not used.
TokenInput BuildToken(std::span<const Pose2D, kParticles> motion_poses,
                      std::span<const Pose2D, kParticles> matched_poses, float input_scale_per_m);

}  // namespace doa::nn
