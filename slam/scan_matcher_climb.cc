// The scan matcher's searches around its score (scan_matcher.cc): GMapping's hill climbing, coarse
// to fine, and the numerical Hessian of the matching cost.
#include <array>

#include "slam/scan_matcher.h"

namespace doa::slam {

double ScanMatcher::Optimize(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& initial,
                             Pose2D& best, int* evaluations) const {
  return OptimizeCoarseToFine(map, beams, beams, 0, initial, best, evaluations);
}

double ScanMatcher::OptimizeCoarseToFine(const OccupancyGrid& map, const BeamSet& coarse,
                                         const BeamSet& fine, int coarse_refinements,
                                         const Pose2D& initial, Pose2D& best, int* evaluations,
                                         WindowCache* cache) const {
  // GMapping's loop: each round tries all six moves from the current pose and takes the best;
  // a round without improvement halves both steps and counts a refinement. The search ends on
  // a round without improvement once `iterations` refinements have been made.
  const BeamSet* beams = coarse_refinements > 0 && coarse.count > 0 ? &coarse : &fine;
  if (cache != nullptr) cache->Reset(beams);
  double best_score = -1.0;
  Pose2D current = initial;
  double current_score = CachedScore(map, *beams, current, cache);
  int count = 1;
  double ldelta = config_.lstep_m;
  double adelta = config_.astep_rad;
  int refinement = 0;
  // After a round that moved, the move back to where it came from scores the old (lower) score
  // and cannot be taken: skipping it changes nothing but saves one evaluation in six.
  int skip = -1;
  do {
    if (best_score >= current_score) {
      ++refinement;
      ldelta *= 0.5;
      adelta *= 0.5;
      skip = -1;
      if (beams != &fine && refinement >= coarse_refinements) {
        // The fine steps: scores over the whole set from here on.
        beams = &fine;
        if (cache != nullptr) cache->Reset(beams);
        current_score = CachedScore(map, fine, current, cache);
        ++count;
      }
    }
    best_score = current_score;
    Pose2D best_local = current;
    const Pose2D moves[6] = {
        {current.x_m + ldelta, current.y_m, current.yaw_rad},
        {current.x_m - ldelta, current.y_m, current.yaw_rad},
        {current.x_m, current.y_m - ldelta, current.yaw_rad},
        {current.x_m, current.y_m + ldelta, current.yaw_rad},
        {current.x_m, current.y_m, current.yaw_rad + adelta},
        {current.x_m, current.y_m, current.yaw_rad - adelta},
    };
    int taken = -1;
    for (int m = 0; m < 6; ++m) {
      if (m == skip) continue;
      // Only a move scoring above current_score is taken: evaluations of the others may stop
      // early (ScoreIfAbove), which changes no decision.
      const double score = ScoreIfAbove(map, *beams, moves[m], current_score, cache);
      ++count;
      if (score > current_score) {
        current_score = score;
        best_local = moves[m];
        taken = m;
      }
    }
    // Moves come in opposite pairs (0, 1), (2, 3), (4, 5).
    skip = taken >= 0 ? (taken ^ 1) : -1;
    current = best_local;
  } while (current_score > best_score || refinement < config_.iterations);
  if (beams != &fine) {
    best_score = Score(map, fine, current);
    ++count;
  }
  current.yaw_rad = NormalizeAngleRad(current.yaw_rad);
  best = current;
  if (evaluations != nullptr) *evaluations = count;
  return best_score;
}

Eigen::Matrix3d ScanMatcher::CostHessian(const OccupancyGrid& map, const BeamSet& beams,
                                         const Pose2D& pose) const {
  const std::array<double, 3> h = {config_.hessian_step_m, config_.hessian_step_m,
                                   config_.hessian_step_rad};
  auto cost = [&](double ex, double ey, double et) {
    return -Score(map, beams, {pose.x_m + ex, pose.y_m + ey, pose.yaw_rad + et});
  };
  auto shifted = [&](int i, double si, int j, double sj) {
    std::array<double, 3> e = {0.0, 0.0, 0.0};
    e[static_cast<std::size_t>(i)] += si * h[static_cast<std::size_t>(i)];
    e[static_cast<std::size_t>(j)] += sj * h[static_cast<std::size_t>(j)];
    return cost(e[0], e[1], e[2]);
  };
  const double centre = cost(0.0, 0.0, 0.0);
  Eigen::Matrix3d hessian;
  for (int i = 0; i < 3; ++i) {
    const double hi = h[static_cast<std::size_t>(i)];
    hessian(i, i) = (shifted(i, 1.0, i, 0.0) - 2.0 * centre + shifted(i, -1.0, i, 0.0)) / (hi * hi);
    for (int j = i + 1; j < 3; ++j) {
      const double hj = h[static_cast<std::size_t>(j)];
      const double v = (shifted(i, 1.0, j, 1.0) - shifted(i, 1.0, j, -1.0) -
                        shifted(i, -1.0, j, 1.0) + shifted(i, -1.0, j, -1.0)) /
                       (4.0 * hi * hj);
      hessian(i, j) = v;
      hessian(j, i) = v;
    }
  }
  return hessian;
}

}  // namespace doa::slam
