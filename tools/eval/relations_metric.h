// The relations metric of Kümmerle et al., "On measuring the accuracy of SLAM algorithms",
// Autonomous Robots 27(4), 2009: for each ground-truth relation (t1, t2, δ*) the estimated
// relative pose δ = p(t1)⁻¹ ⊕ p(t2) is compared as e = δ*⁻¹ ⊕ δ; we report mean and standard
// deviation of |translation(e)| and |rotation(e)|. Each relation stamp is matched to the
// trajectory pose nearest in time within a tolerance (relations files carry stamps rounded to
// 5 or 6 decimals, a TUM file to its own precision): a relation with either end unmatched is
// counted, not evaluated.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/pose2d.h"
#include "common/result.h"
#include "common/tum_trajectory.h"

namespace doa::eval {

struct Relation {
  std::int64_t t1_us = 0;
  std::int64_t t2_us = 0;
  Pose2D delta;  // true relative pose, in the frame of the pose at t1
};

// `t1 t2 dx dy dz roll pitch yaw` per line; '#' comments and blank lines skipped.
Result<std::vector<Relation>> ParseRelations(const std::string& text, const std::string& source);
Result<std::vector<Relation>> ReadRelationsFile(const std::string& path);

struct RelationsResult {
  std::size_t relations = 0;  // evaluated
  std::size_t unmatched = 0;  // a stamp had no pose within the tolerance
  double trans_abs_mean_m = 0.0;
  double trans_abs_std_m = 0.0;
  double rot_abs_mean_deg = 0.0;
  double rot_abs_std_deg = 0.0;
  double trans_sq_mean_m2 = 0.0;
  double rot_sq_mean_deg2 = 0.0;
};

struct RelationsOptions {
  double max_stamp_difference_s = 1e-3;
};

RelationsResult EvaluateRelations(const Trajectory& trajectory,
                                  const std::vector<Relation>& relations,
                                  const RelationsOptions& options = {});

}  // namespace doa::eval
