#include "slam/scan_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "slam/score_kernel.h"

namespace doa::slam {

namespace {

// exp(−t) for the score's arguments t = d²/σ ≥ 0, which are small (d is at most about two
// cells): a table over t ∈ [0, 1] with linear interpolation, within 3e-8 of std::exp and much
// cheaper than a libm call; larger t goes to std::exp.
constexpr int kExpTableSteps = 2048;

struct ExpTable {
  ExpTable() {
    for (int i = 0; i <= kExpTableSteps + 1; ++i) {
      values[static_cast<std::size_t>(i)] = std::exp(-static_cast<double>(i) / kExpTableSteps);
    }
  }
  double ExpOfNegative(double t) const {
    const double u = t * kExpTableSteps;
    if (!(u < kExpTableSteps)) return std::exp(-t);
    const int i = static_cast<int>(u);
    const double f = u - static_cast<double>(i);
    const double lo = values[static_cast<std::size_t>(i)];
    return lo + f * (values[static_cast<std::size_t>(i) + 1] - lo);
  }
  std::array<double, kExpTableSteps + 2> values{};
};

const ExpTable kExp;

// ScoreIfAbove tests the bound every this many beams (a power of two), and keeps this margin
// below the threshold so that the rounding of the remaining additions cannot matter.
constexpr std::uint32_t kCutoffStride = 16;
constexpr double kCutoffMargin = 1e-6;

}  // namespace

RangeLimits ResolveRangeLimits(const FilterConfig& config, const LaserScan& scan) {
  RangeLimits limits;
  limits.max_range_m =
      config.max_range_m > 0.0 ? config.max_range_m : static_cast<double>(scan.max_range_m) - 0.01;
  limits.max_urange_m = config.max_urange_m > 0.0
                            ? std::min(config.max_urange_m, limits.max_range_m)
                            : limits.max_range_m;
  return limits;
}

void PrepareMatchBeams(const LaserScan& scan, const RangeLimits& limits, double delta_m,
                       double free_cell_ratio, int step, BeamSet& out) {
  out.count = 0;
  const double free_back_m = free_cell_ratio * delta_m;
  const std::uint32_t stride = static_cast<std::uint32_t>(std::max(step, 1));
  const std::uint32_t n = std::min<std::uint32_t>(scan.beam_count, LaserScan::kMaxBeams);
  for (std::uint32_t i = 0; i < n; i += stride) {
    const double r = static_cast<double>(scan.range_m[i]);
    // GMapping skips r == 0 and r > usable range in the score; no-return (inf) and NaN too.
    if (!(r > 0.0) || !(r <= limits.max_urange_m)) continue;
    const double a = static_cast<double>(scan.angle_rad[i]);
    const double c = std::cos(a);
    const double s = std::sin(a);
    const std::uint32_t k = out.count++;
    out.hit_x[k] = r * c;
    out.hit_y[k] = r * s;
    out.free_x[k] = (r - free_back_m) * c;
    out.free_y[k] = (r - free_back_m) * s;
  }
}

ScanMatcher::ScanMatcher(const MatcherConfig& config, const Pose2D& laser_mount)
    : config_(config),
      laser_mount_(laser_mount),
      inv_sigma_(1.0 / config.sigma),
      inv_lsigma_(1.0 / config.lsigma) {}

template <bool kWithLikelihood>
ScoreAndLikelihood ScanMatcher::EvaluateKernel1(const OccupancyGrid& map, const BeamSet& beams,
                                                const Pose2D& pose, double threshold) const {
  // GMapping's defaults (kernelSize 1, the free-cell check off): the 3×3 search is
  // internal::NearestMeanD2 (NEON on aarch64), in cell units; the rest as in Evaluate below.
  const Pose2D lp = Compose(pose, laser_mount_);
  const double c = std::cos(lp.yaw_rad);
  const double s = std::sin(lp.yaw_rad);
  const double inv_delta = map.inv_delta();
  const double cell_area = map.delta_m() * map.delta_m();
  const double score_scale = cell_area * inv_sigma_;  // cells² → the exponent d²/σ
  const double likelihood_scale = cell_area * inv_lsigma_;
  const double no_hit = -0.5 * inv_lsigma_;
  ScoreAndLikelihood result;
  for (std::uint32_t b = 0; b < beams.count; ++b) {
    if (!kWithLikelihood && (b & (kCutoffStride - 1)) == 0 &&
        result.score + static_cast<double>(beams.count - b) <= threshold) {
      result.complete = false;
      return result;
    }
    const double hx = lp.x_m + c * beams.hit_x[b] - s * beams.hit_y[b];
    const double hy = lp.y_m + s * beams.hit_x[b] + c * beams.hit_y[b];
    const int ihx = map.CellIndex(hx);
    const int ihy = map.CellIndex(hy);
    const auto rx = static_cast<float>(hx * inv_delta - static_cast<double>(ihx));
    const auto ry = static_cast<float>(hy * inv_delta - static_cast<double>(ihy));
    const int lx = ihx & kTileMask;
    const int ly = ihy & kTileMask;
    float d2 = internal::kNoMatchD2;
    if (lx >= 1 && lx < kTileSize - 1 && ly >= 1 && ly < kTileSize - 1) {
      // The window lies in one tile (7 beams in 8 with 16-cell tiles): read it in place.
      if (const Tile* tile = map.TileFor(ihx, ihy); tile != nullptr) {
        const Cell* row = &tile->cells[OccupancyGrid::LocalIndex(ihx - 1, ihy)];
        const Cell* const rows[3] = {row - kTileSize, row, row + kTileSize};
        d2 = internal::NearestMeanD2(rows, rx, ry);
      }
    } else {
      // The window straddles tiles: gather it (unknown cells outside the map).
      Cell window[3][4] = {};
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          window[dy + 1][dx + 1] = map.At(ihx + dx, ihy + dy);
        }
      }
      const Cell* const rows[3] = {window[0], window[1], window[2]};
      d2 = internal::NearestMeanD2(rows, rx, ry);
    }
    const bool found = d2 < internal::kNoMatchD2;
    if (found) {
      result.score += kExp.ExpOfNegative(static_cast<double>(d2) * score_scale);
      ++result.matched;
    }
    if constexpr (kWithLikelihood) {
      result.likelihood += found ? -static_cast<double>(d2) * likelihood_scale : no_hit;
    }
  }
  return result;
}

template <bool kWithLikelihood, int kFixedK, bool kCheckFree>
ScoreAndLikelihood ScanMatcher::Evaluate(const OccupancyGrid& map, const BeamSet& beams,
                                         const Pose2D& pose, double threshold) const {
  const Pose2D lp = Compose(pose, laser_mount_);
  const double c = std::cos(lp.yaw_rad);
  const double s = std::sin(lp.yaw_rad);
  // kFixedK ≥ 0 lets the compiler unroll the (2k+1)² search for GMapping's kernelSize 1.
  const int k = kFixedK >= 0 ? kFixedK : config_.kernel_size;
  const double delta = map.delta_m();
  const double mean_unit = map.delta_m() / 65536.0;
  const double no_hit = -0.5 * inv_lsigma_;
  ScoreAndLikelihood result;
  for (std::uint32_t b = 0; b < beams.count; ++b) {
    // Every beam adds at most exp(0) = 1 to the score: once even all the remaining beams could
    // not lift it above `threshold`, the caller (which only compares) has its answer.
    if (!kWithLikelihood && (b & (kCutoffStride - 1)) == 0 &&
        result.score + static_cast<double>(beams.count - b) <= threshold) {
      result.complete = false;
      return result;
    }
    const double hx = lp.x_m + c * beams.hit_x[b] - s * beams.hit_y[b];
    const double hy = lp.y_m + s * beams.hit_x[b] + c * beams.hit_y[b];
    const int ihx = map.CellIndex(hx);
    const int ihy = map.CellIndex(hy);
    // The cell one free step back along the beam, relative to the hit cell.
    int ofx = 0;
    int ofy = 0;
    if constexpr (kCheckFree) {
      const double fx = lp.x_m + c * beams.free_x[b] - s * beams.free_y[b];
      const double fy = lp.y_m + s * beams.free_x[b] + c * beams.free_y[b];
      ofx = map.CellIndex(fx) - ihx;
      ofy = map.CellIndex(fy) - ihy;
    }
    // The hit relative to the centre of its cell: cell (ihx + dx, ihy + dy) has its mean at
    // (dx·delta + mean_dx·unit, ...) from there.
    const double rx = hx - map.CellCentre(ihx);
    const double ry = hy - map.CellCentre(ihy);
    double best_d2 = std::numeric_limits<double>::infinity();
    // Distance first (cheap), the free-cell check only when the cell would be the new best:
    // the same minimum over the cells that pass both tests, with fewer lookups.
    auto closer = [&](int dx, int dy, const Cell& cell, double& d2) {
      const double mx = rx - static_cast<double>(dx) * delta - cell.mean_dx * mean_unit;
      const double my = ry - static_cast<double>(dy) * delta - cell.mean_dy * mean_unit;
      d2 = mx * mx + my * my;
      return d2 < best_d2;
    };
    const int lx = ihx & kTileMask;
    const int ly = ihy & kTileMask;
    const bool window_in_tile = lx >= k && lx < kTileSize - k && ly >= k && ly < kTileSize - k;
    const Tile* tile = window_in_tile ? map.TileFor(ihx, ihy) : nullptr;
    if (tile != nullptr) {
      // The search window lies in one tile: address its cells directly.
      const Cell* centre = &tile->cells[OccupancyGrid::LocalIndex(ihx, ihy)];
      const Cell* free_centre = nullptr;
      if constexpr (kCheckFree) {
        const bool free_inside =
            lx + ofx >= k && lx + ofx < kTileSize - k && ly + ofy >= k && ly + ofy < kTileSize - k;
        free_centre = free_inside ? centre + (ofy * kTileSize + ofx) : nullptr;
      }
#pragma GCC unroll 5
      for (int dy = -k; dy <= k; ++dy) {
#pragma GCC unroll 5
        for (int dx = -k; dx <= k; ++dx) {
          const Cell& cell = centre[dy * kTileSize + dx];
          double d2 = 0.0;
          if (!cell.IsOccupied() || !closer(dx, dy, cell, d2)) continue;
          if constexpr (kCheckFree) {
            const Cell& free_cell = free_centre != nullptr ? free_centre[dy * kTileSize + dx]
                                                           : map.At(ihx + dx + ofx, ihy + dy + ofy);
            if (!free_cell.IsFreeOrUnknown()) continue;
          }
          best_d2 = d2;
        }
      }
    } else if (!window_in_tile) {
      // The window straddles tiles: cell by cell.
      for (int dy = -k; dy <= k; ++dy) {
        for (int dx = -k; dx <= k; ++dx) {
          const Cell& cell = map.At(ihx + dx, ihy + dy);
          double d2 = 0.0;
          if (!cell.IsOccupied() || !closer(dx, dy, cell, d2)) continue;
          if constexpr (kCheckFree) {
            if (!map.At(ihx + dx + ofx, ihy + dy + ofy).IsFreeOrUnknown()) continue;
          }
          best_d2 = d2;
        }
      }
    }
    // (Otherwise the window lies in an unknown tile: nothing to match.)
    const bool found = best_d2 < std::numeric_limits<double>::infinity();
    if (found) {
      result.score += kExp.ExpOfNegative(best_d2 * inv_sigma_);
      ++result.matched;
    }
    if constexpr (kWithLikelihood) {
      result.likelihood += found ? -best_d2 * inv_lsigma_ : no_hit;
    }
  }
  return result;
}

template <bool kWithLikelihood>
ScoreAndLikelihood ScanMatcher::Evaluate(const OccupancyGrid& map, const BeamSet& beams,
                                         const Pose2D& pose, double threshold) const {
  if (config_.free_cell_check) {
    if (config_.kernel_size == 1)
      return Evaluate<kWithLikelihood, 1, true>(map, beams, pose, threshold);
    return Evaluate<kWithLikelihood, -1, true>(map, beams, pose, threshold);
  }
  if (config_.kernel_size == 1)
    return EvaluateKernel1<kWithLikelihood>(map, beams, pose, threshold);
  return Evaluate<kWithLikelihood, -1, false>(map, beams, pose, threshold);
}

double ScanMatcher::Score(const OccupancyGrid& map, const BeamSet& beams,
                          const Pose2D& pose) const {
  return Evaluate<false>(map, beams, pose, -std::numeric_limits<double>::infinity()).score;
}

double ScanMatcher::ScoreIfAbove(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& pose,
                                 double threshold) const {
  const ScoreAndLikelihood r = Evaluate<false>(map, beams, pose, threshold - kCutoffMargin);
  return r.complete ? r.score : -std::numeric_limits<double>::infinity();
}

ScoreAndLikelihood ScanMatcher::LikelihoodAndScore(const OccupancyGrid& map, const BeamSet& beams,
                                                   const Pose2D& pose) const {
  return Evaluate<true>(map, beams, pose, -std::numeric_limits<double>::infinity());
}

double ScanMatcher::Optimize(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& initial,
                             Pose2D& best, int* evaluations) const {
  // GMapping's loop: each round tries all six moves from the current pose and takes the best;
  // a round without improvement halves both steps and counts a refinement. The search ends on
  // a round without improvement once `iterations` refinements have been made.
  double best_score = -1.0;
  Pose2D current = initial;
  double current_score = Score(map, beams, current);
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
      const double score = ScoreIfAbove(map, beams, moves[m], current_score);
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
