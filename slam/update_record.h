// What one filter update exposes to the degeneracy step and to the network: for every particle
// the pose after the motion model (p_u) and after scan matching (p_z) with the match quality, and
// after the fusion what was chosen. Spans point into the filter's own buffers and stay valid
// until the next call to AddReading/ProcessReading.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>

#include "common/pose2d.h"
#include "slam/scan_information.h"

namespace doa::slam {

struct ParticleRecord {
  Pose2D motion_pose;        // p_u: the particle after the motion model
  Pose2D matched_pose;       // p_z: after scan matching (= p_u when the match failed)
  double match_score = 0.0;  // GMapping score at p_z, about the number of beams at best
  // Hessian of the matching cost −score(x, y, θ) at p_z (numerical, steps in
  // MatcherConfig::hessian_step_*); zero unless MatcherConfig::compute_hessian.
  Eigen::Matrix3d match_hessian = Eigen::Matrix3d::Zero();
  bool match_failed = false;            // score ≤ minimum_score: p_z = p_u
  std::uint32_t match_evaluations = 0;  // score evaluations the hill climbing made
};

struct UpdateRecord {
  std::int64_t stamp_ns = 0;                  // the triggering scan's first_stamp_ns
  std::uint64_t update_index = 0;             // 0 for the first update after the initial scan
  std::uint64_t reading_index = 0;            // index of the triggering reading (0-based)
  Pose2D odometry_pose;                       // odometry pose given with the triggering reading
  std::span<const ParticleRecord> particles;  // N records
  // Normalised weights and Neff of the particles *before* this update's likelihood.
  std::span<const double> prior_weights;
  double prior_neff = 0.0;
  Eigen::Vector2d g_u = Eigen::Vector2d::Zero();  // centroid of p_u (x, y)
  Eigen::Vector2d g_z = Eigen::Vector2d::Zero();  // centroid of p_z (x, y)
  std::uint32_t beams_used = 0;                   // beams in the matcher after decimation
  // The triggering scan's point-to-line information (laser frame): which direction it leaves
  // unconstrained. Computed for FusionMode::kDegenerateDirection only (else left at its default).
  ScanInformation scan_information;
};

struct UpdateOutcome {
  double degeneracy_factor = 0.0;  // a as given (clamped to [0, 1])
  double fused_factor = 0.0;  // a_f, what the fusion applied (FilterConfig::fusion_factor_deadband)
  Eigen::Vector2d g_c = Eigen::Vector2d::Zero();  // centroid of the fused cloud p_c
  std::span<const Pose2D> chosen_poses;           // per particle, the better of p_z and p_c
  std::span<const double> fused_scores;           // per particle, the score of p_c (NaN when a = 0)
  std::uint32_t fused_chosen = 0;                 // particles whose p_c scored better than p_z
  std::span<const double> weights;                // normalised weights after the likelihood
  double neff = 0.0;  // 1 / Σ w² after the likelihood, before resampling
  bool resampled = false;
  std::size_t best_particle = 0;  // largest accumulated weight sum, after resampling
  Pose2D best_pose;
  double mean_score = 0.0;  // mean scan-match score of the chosen poses
};

}  // namespace doa::slam
