// Absolute trajectory error (ATE) and relative pose error (RPE) of a planar trajectory against
// ground truth, as evo computes them for TUM files, in SE(2):
//  - association: each estimated pose is paired with the ground truth interpolated at its
//    stamp (linear in x, y; shortest arc in yaw) from the two samples around it when they are at
//    most max_interpolation_gap_s apart; otherwise the nearest sample within max_dt_s; otherwise
//    the pose is unmatched (counted);
//  - "shared start" (unaligned): the estimate is moved rigidly so its first matched pose equals
//    the ground truth there — what a SLAM system started at the true origin reports;
//  - "aligned": the SE(2) Umeyama/Horn fit (rotation + translation, no scale) of the matched
//    positions minimising the squared error;
//  - RPE over `rpe_delta_m`: for every pose i, the first pose j whose ground-truth path length
//    from i reaches delta; error = |translation(gt_i⁻¹ gt_j) − translation(est_i⁻¹ est_j)|.
#pragma once

#include <cstddef>
#include <vector>

#include "common/pose2d.h"
#include "common/result.h"
#include "common/tum_trajectory.h"

namespace doa::eval {

struct AteOptions {
  double max_interpolation_gap_s = 0.1;
  double max_dt_s = 0.02;
  double rpe_delta_m = 1.0;
};

struct ErrorStats {
  double rmse_m = 0.0;
  double mean_m = 0.0;
  double max_m = 0.0;
  double max_x_m = 0.0;  // max |x_est − x_gt| (ground-truth frame)
  double max_y_m = 0.0;
};

// One matched pose, for plots: time, ground truth, and the estimate in both alignments.
struct MatchedPose {
  double stamp_s = 0.0;
  Pose2D truth;
  Pose2D shared_start;
  Pose2D aligned;
};

struct AteResult {
  std::size_t matched = 0;
  std::size_t unmatched = 0;
  ErrorStats shared_start;
  ErrorStats aligned;
  Pose2D alignment;  // estimate → ground truth (aligned variant)
  double rpe_rmse_m = 0.0;
  double rpe_mean_m = 0.0;
  double rpe_max_m = 0.0;
  std::size_t rpe_pairs = 0;
  double path_length_m = 0.0;  // ground truth over the matched span
  std::vector<MatchedPose> poses;
};

// Ground truth at `stamp_s` by the association rule above; false when there is none.
bool GroundTruthAt(const Trajectory& gt, double stamp_s, const AteOptions& options, Pose2D& out);

// Least-squares SE(2) transform T minimising Σ |b_i − T·a_i|² over positions.
Pose2D FitSe2(const std::vector<Pose2D>& a, const std::vector<Pose2D>& b);

// Errors of `estimate` against `gt` (both sorted by stamp). Fewer than two matched poses is
// an error.
Result<AteResult> EvaluateAte(const Trajectory& estimate, const Trajectory& gt,
                              const AteOptions& options = {});

}  // namespace doa::eval
