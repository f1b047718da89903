// GMapping's scan matcher, reimplemented: the score Σ exp(−d²/σ) over beam endpoints with a
// (2k+1)² cell search and a free-cell check, the likelihood −d²/lsigma, greedy hill climbing over
// x, y, θ with step halving, and a numerical Hessian of the matching cost for the degeneracy rule.
// A BeamSet is the scan prepared once per reading (laser-frame endpoints); every evaluation is
// then allocation-free and const, so particles can be matched on several threads at once.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "common/laser_scan.h"
#include "common/pose2d.h"
#include "slam/filter_config.h"
#include "slam/occupancy_grid.h"

namespace doa::slam {

// Laser-frame endpoints of the beams one computation uses: the hit point and the point one free
// step (free_cell_ratio · delta) back along the beam.
struct BeamSet {
  std::uint32_t count = 0;
  std::array<double, LaserScan::kMaxBeams> hit_x{};
  std::array<double, LaserScan::kMaxBeams> hit_y{};
  std::array<double, LaserScan::kMaxBeams> free_x{};
  std::array<double, LaserScan::kMaxBeams> free_y{};
};

// Usable range window resolved against the scan (slam_gmapping: maxRange = sensor max − 0.01,
// maxUrange = maxRange).
struct RangeLimits {
  double max_range_m = 0.0;
  double max_urange_m = 0.0;
};
RangeLimits ResolveRangeLimits(const FilterConfig& config, const LaserScan& scan);

// Beams for matching: returns (finite, > 0, ≤ max_urange) taking every `step`-th beam.
void PrepareMatchBeams(const LaserScan& scan, const RangeLimits& limits, double delta_m,
                       double free_cell_ratio, int step, BeamSet& out);

struct ScoreAndLikelihood {
  double score = 0.0;
  double likelihood = 0.0;  // log domain
  std::uint32_t matched = 0;
  bool complete = true;  // false: ScoreIfAbove stopped early (score is then a partial sum)
};

class ScanMatcher {
 public:
  ScanMatcher(const MatcherConfig& config, const Pose2D& laser_mount);

  // GMapping's score() at a robot pose.
  double Score(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& pose) const;
  // Score() when it exceeds `threshold`, else −∞ — possibly without looking at every beam: each
  // beam adds at most 1, so the sum is abandoned once the remaining beams cannot lift it above
  // the threshold. The hill climbing only compares scores, so its result does not change.
  double ScoreIfAbove(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& pose,
                      double threshold) const;
  // GMapping's likelihoodAndScore().
  ScoreAndLikelihood LikelihoodAndScore(const OccupancyGrid& map, const BeamSet& beams,
                                        const Pose2D& pose) const;
  // GMapping's optimize(): hill climbing from `initial`; returns the best score, `best` gets
  // the pose. `evaluations` (optional) counts score() calls.
  double Optimize(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& initial,
                  Pose2D& best, int* evaluations = nullptr) const;
  // Hessian of −score at `pose` by central differences (steps from the config).
  Eigen::Matrix3d CostHessian(const OccupancyGrid& map, const BeamSet& beams,
                              const Pose2D& pose) const;

  const MatcherConfig& config() const { return config_; }

 private:
  // The score loop; without the likelihood it stops once it cannot exceed `threshold`.
  template <bool kWithLikelihood>
  ScoreAndLikelihood Evaluate(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& pose,
                              double threshold) const;
  template <bool kWithLikelihood>
  ScoreAndLikelihood EvaluateKernel1(const OccupancyGrid& map, const BeamSet& beams,
                                     const Pose2D& pose, double threshold) const;
  template <bool kWithLikelihood, int kFixedK, bool kCheckFree>
  ScoreAndLikelihood Evaluate(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& pose,
                              double threshold) const;

  MatcherConfig config_;
  Pose2D laser_mount_;
  double inv_sigma_;
  double inv_lsigma_;
};

}  // namespace doa::slam
