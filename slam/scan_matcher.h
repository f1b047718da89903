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
#include "slam/score_kernel.h"

namespace doa::slam {

// Laser-frame endpoints of the beams one computation uses: the hit point and the point one free
// step (free_cell_ratio · delta) back along the beam.
struct BeamSet {
  std::uint32_t count = 0;
  std::array<double, LaserScan::kMaxBeams> hit_x{};
  std::array<double, LaserScan::kMaxBeams> hit_y{};
  std::array<double, LaserScan::kMaxBeams> free_x{};
  std::array<double, LaserScan::kMaxBeams> free_y{};
  // The hit points in cells of cell_m (the score's arithmetic, ScanMatcher): set by
  // PrepareMatchBeams and the beam selection (SetHitCells).
  double cell_m = 0.0;
  std::array<float, LaserScan::kMaxBeams> cell_x{};
  std::array<float, LaserScan::kMaxBeams> cell_y{};
  // Appends the beam scan.range_m[scan_index] (the caller has checked its range), the free point
  // free_back_m before the hit, the cells in cell_size_m.
  void Add(const LaserScan& scan, std::uint32_t scan_index, double free_back_m, double cell_size_m);
  void SetHitCells(std::uint32_t k, double cell_size_m) {
    cell_m = cell_size_m;
    cell_x[k] = static_cast<float>(hit_x[k] / cell_size_m);
    cell_y[k] = static_cast<float>(hit_y[k] / cell_size_m);
  }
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

// What one hill climb remembers per beam between its evaluations: the cell the beam's endpoint
// fell in and that cell's 3×3 window, decoded (slam/score_kernel.h). The climb's moves are
// small, so most endpoints stay in their cell from one evaluation to the next and skip the tile
// lookups and the decoding. Valid for one map and one beam set (Reset); the score is the same
// with or without it.
struct WindowCache {
  static constexpr std::uint32_t kCapacity = 512;  // beams; a larger set is evaluated uncached
  static constexpr int kWays = 2;  // the climb's moves straddle a cell border and come back
  void Reset(const BeamSet* beams);
  bool Covers(const BeamSet* beams) const { return set == beams; }

  struct Entry {
    std::int32_t cell_x = 0;
    std::int32_t cell_y = 0;
    bool mapped = false;  // false: the window lies in an unknown tile
    internal::DecodedWindow window;
  };
  const BeamSet* set = nullptr;
  std::array<std::array<Entry, kWays>, kCapacity> entries{};
  std::array<std::uint8_t, kCapacity> next_victim{};
  Cell gather[12];  // scratch for a window across tiles
};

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
  // The same climb, coarse to fine: while fewer than `coarse_refinements` step halvings have
  // been made (the large steps, where a move is decided by many beams at once) the scores use
  // `coarse`, then `fine` (the current pose is re-scored when the set changes). Returns the
  // score over `fine`. coarse_refinements = 0 or an empty coarse set is Optimize(fine).
  // `cache` (optional, kernel_size 1 without the free-cell check only) speeds the climb up.
  double OptimizeCoarseToFine(const OccupancyGrid& map, const BeamSet& coarse, const BeamSet& fine,
                              int coarse_refinements, const Pose2D& initial, Pose2D& best,
                              int* evaluations = nullptr, WindowCache* cache = nullptr) const;
  // Hessian of −score at `pose` by central differences (steps from the config).
  Eigen::Matrix3d CostHessian(const OccupancyGrid& map, const BeamSet& beams,
                              const Pose2D& pose) const;

  const MatcherConfig& config() const { return config_; }

 private:
  // The score; without the likelihood it stops once it cannot exceed `threshold`. Dispatches to
  // one of two nearest-hit searches (kernel size 1 in float cells, or any kernel size and the
  // free-cell check in metres), both summed by the one score loop of scan_matcher.cc.
  template <bool kWithLikelihood>
  ScoreAndLikelihood Evaluate(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& pose,
                              double threshold, WindowCache* cache = nullptr) const;
  template <bool kWithLikelihood>
  ScoreAndLikelihood EvaluateKernel1(const OccupancyGrid& map, const BeamSet& beams,
                                     const Pose2D& pose, double threshold,
                                     WindowCache* cache) const;
  double ScoreIfAbove(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& pose,
                      double threshold, WindowCache* cache) const;
  // Score() through the climb's cache.
  double CachedScore(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& pose,
                     WindowCache* cache) const;
  template <bool kWithLikelihood, int kFixedK, bool kCheckFree>
  ScoreAndLikelihood Evaluate(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& pose,
                              double threshold) const;

  MatcherConfig config_;
  Pose2D laser_mount_;
  double inv_sigma_;
  double inv_lsigma_;
};

}  // namespace doa::slam
