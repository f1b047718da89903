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

// Rounding to the nearest cell by truncation: endpoints lie within kRoundBiasInt cells of the
// laser (1.6 km at 5 cm), so the biased value is positive.
constexpr int kRoundBiasInt = 32768;
constexpr float kRoundBias = 32768.5F;

// Four unknown cells: a window row that lies in a tile nobody has written (the score kernel
// reads four cells from a row start).
const Cell kUnknownRow[4] = {};

// The 3×3 window around cell (ihx, ihy) as three row pointers of four readable cells each
// (slam/score_kernel.h): in place when the window lies in one tile (7 beams in 10 with 16-cell
// tiles), row by row otherwise — a row in one tile read in place, a row across two tiles
// gathered into `gather` (12 cells). rows[0] stays nullptr when the window's tile is unknown
// (nothing to match there).
void FindWindow(const OccupancyGrid& map, int ihx, int ihy, Cell* gather, const Cell* rows[3]) {
  const int lx = ihx & kTileMask;
  const int ly = ihy & kTileMask;
  const bool row_in_tile = lx >= 1 && lx < kTileSize - 1;
  if (row_in_tile && ly >= 1 && ly < kTileSize - 1) {
    if (const Tile* tile = map.TileFor(ihx, ihy); tile != nullptr) {
      const Cell* row = &tile->cells[OccupancyGrid::LocalIndex(ihx - 1, ihy)];
      rows[0] = row - kTileSize;
      rows[1] = row;
      rows[2] = row + kTileSize;
    }
    return;
  }
  const int x0 = ihx - 1;
  for (int r = 0; r < 3; ++r) {
    const int y = ihy - 1 + r;
    if (row_in_tile) {
      const Tile* tile = map.TileFor(ihx, y);
      rows[r] = tile != nullptr ? &tile->cells[OccupancyGrid::LocalIndex(x0, y)] : kUnknownRow;
      continue;
    }
    Cell* row = gather + 4 * r;
    const Tile* left = map.TileFor(x0, y);
    const Tile* right = map.TileFor(x0 + 2, y);
    for (int c = 0; c < 4; ++c) {
      const int x = x0 + c;
      const Tile* tile = (x >> kTileShift) == (x0 >> kTileShift) ? left : right;
      row[c] = c < 3 && tile != nullptr ? tile->cells[OccupancyGrid::LocalIndex(x, y)] : Cell{};
    }
    rows[r] = row;
  }
}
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
    out.SetHitCells(k, delta_m);
  }
}

ScanMatcher::ScanMatcher(const MatcherConfig& config, const Pose2D& laser_mount)
    : config_(config),
      laser_mount_(laser_mount),
      inv_sigma_(1.0 / config.sigma),
      inv_lsigma_(1.0 / config.lsigma) {}

void WindowCache::Reset(const BeamSet* beams) {
  set = beams != nullptr && beams->count <= kCapacity ? beams : nullptr;
  if (set == nullptr) return;
  for (std::uint32_t b = 0; b < set->count; ++b) {
    for (Entry& e : entries[b]) e.cell_x = std::numeric_limits<std::int32_t>::min();
    next_victim[b] = 0;
  }
}

template <bool kWithLikelihood>
ScoreAndLikelihood ScanMatcher::EvaluateKernel1(const OccupancyGrid& map, const BeamSet& beams,
                                                const Pose2D& pose, double threshold,
                                                WindowCache* cache) const {
  if (cache != nullptr && !cache->Covers(&beams)) cache = nullptr;
  // GMapping's defaults (kernelSize 1, the free-cell check off): the 3×3 search is
  // internal::NearestD2 (NEON on aarch64), in cell units; the rest as in Evaluate below.
  // The laser pose (heading not normalised: only its sine and cosine are used).
  const double c0 = std::cos(pose.yaw_rad);
  const double s0 = std::sin(pose.yaw_rad);
  const double lx = pose.x_m + c0 * laser_mount_.x_m - s0 * laser_mount_.y_m;
  const double ly = pose.y_m + s0 * laser_mount_.x_m + c0 * laser_mount_.y_m;
  const double yaw = pose.yaw_rad + laser_mount_.yaw_rad;
  const double c = laser_mount_.yaw_rad == 0.0 ? c0 : std::cos(yaw);
  const double s = laser_mount_.yaw_rad == 0.0 ? s0 : std::sin(yaw);
  const double inv_delta = map.inv_delta();
  // Cell units relative to the cell left-below the laser (cell i spans [i − ½, i + ½)).
  const double ux = lx * inv_delta + 0.5;
  const double uy = ly * inv_delta + 0.5;
  const double floor_x = std::floor(ux);
  const double floor_y = std::floor(uy);
  const int origin_x = static_cast<int>(floor_x);
  const int origin_y = static_cast<int>(floor_y);
  const auto fx = static_cast<float>(ux - floor_x) - 0.5F;
  const auto fy = static_cast<float>(uy - floor_y) - 0.5F;
  const auto fc = static_cast<float>(c);
  const auto fs = static_cast<float>(s);
  const double cell_area = map.delta_m() * map.delta_m();
  const double score_scale = cell_area * inv_sigma_;  // cells² → the exponent d²/σ
  const double likelihood_scale = cell_area * inv_lsigma_;
  const double no_hit = -0.5 * inv_lsigma_;
  double score = 0.0;
  double likelihood = 0.0;
  std::uint32_t matched = 0;
  Cell gather[12];  // a window across tiles, when there is no cache
  ScoreAndLikelihood result;
  for (std::uint32_t b = 0; b < beams.count; ++b) {
    if (!kWithLikelihood && (b & (kCutoffStride - 1)) == 0 &&
        score + static_cast<double>(beams.count - b) <= threshold) {
      result.score = score;
      result.matched = matched;
      result.complete = false;
      return result;
    }
    // The endpoint in cells from the origin cell: float is exact enough within a scan's reach
    // (a 25 m beam is 500 cells: 1.5 µm resolution), the cell index an integer add.
    const float hx = fx + (fc * beams.cell_x[b] - fs * beams.cell_y[b]);
    const float hy = fy + (fs * beams.cell_x[b] + fc * beams.cell_y[b]);
    // Round to the nearest cell centre: truncation of a positive number is its floor.
    const int gx = static_cast<int>(hx + kRoundBias) - kRoundBiasInt;
    const int gy = static_cast<int>(hy + kRoundBias) - kRoundBiasInt;
    const int ihx = origin_x + gx;
    const int ihy = origin_y + gy;
    const float rx = hx - static_cast<float>(gx);
    const float ry = hy - static_cast<float>(gy);
    float d2 = internal::kNoMatchD2;
    if (cache != nullptr) {
      std::array<WindowCache::Entry, WindowCache::kWays>& ways = cache->entries[b];
      WindowCache::Entry* entry = nullptr;
      for (WindowCache::Entry& e : ways) {
        if (e.cell_x == ihx && e.cell_y == ihy) entry = &e;
      }
      if (entry == nullptr) {
        // A new cell for this beam: find and decode its window once, over the older way.
        entry = &ways[cache->next_victim[b]];
        cache->next_victim[b] =
            static_cast<std::uint8_t>((cache->next_victim[b] + 1) % WindowCache::kWays);
        entry->cell_x = ihx;
        entry->cell_y = ihy;
        const Cell* rows[3] = {nullptr, nullptr, nullptr};
        FindWindow(map, ihx, ihy, cache->gather, rows);
        entry->mapped = rows[0] != nullptr;
        if (rows[0] != nullptr) internal::DecodeWindow(rows, entry->window);
      }
      if (entry->mapped) d2 = internal::NearestD2(entry->window, rx, ry);
    } else {
      const Cell* rows[3] = {nullptr, nullptr, nullptr};
      FindWindow(map, ihx, ihy, gather, rows);
      if (rows[0] != nullptr) d2 = internal::NearestMeanD2(rows, rx, ry);
    }
    const bool found = d2 < internal::kNoMatchD2;
    if (found) {
      score += kExp.ExpOfNegative(static_cast<double>(d2) * score_scale);
      ++matched;
    }
    if constexpr (kWithLikelihood) {
      likelihood += found ? -static_cast<double>(d2) * likelihood_scale : no_hit;
    }
  }
  result.score = score;
  result.likelihood = likelihood;
  result.matched = matched;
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
                                         const Pose2D& pose, double threshold,
                                         WindowCache* cache) const {
  if (config_.free_cell_check) {
    if (config_.kernel_size == 1)
      return Evaluate<kWithLikelihood, 1, true>(map, beams, pose, threshold);
    return Evaluate<kWithLikelihood, -1, true>(map, beams, pose, threshold);
  }
  // The fast kernel needs the beams in the map's cells (BeamSet::cell_m).
  if (config_.kernel_size == 1 && beams.cell_m == map.delta_m())
    return EvaluateKernel1<kWithLikelihood>(map, beams, pose, threshold, cache);
  return Evaluate<kWithLikelihood, -1, false>(map, beams, pose, threshold);
}

double ScanMatcher::Score(const OccupancyGrid& map, const BeamSet& beams,
                          const Pose2D& pose) const {
  return Evaluate<false>(map, beams, pose, -std::numeric_limits<double>::infinity()).score;
}

double ScanMatcher::ScoreIfAbove(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& pose,
                                 double threshold) const {
  return ScoreIfAbove(map, beams, pose, threshold, nullptr);
}

double ScanMatcher::ScoreIfAbove(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& pose,
                                 double threshold, WindowCache* cache) const {
  const ScoreAndLikelihood r = Evaluate<false>(map, beams, pose, threshold - kCutoffMargin, cache);
  return r.complete ? r.score : -std::numeric_limits<double>::infinity();
}

ScoreAndLikelihood ScanMatcher::LikelihoodAndScore(const OccupancyGrid& map, const BeamSet& beams,
                                                   const Pose2D& pose) const {
  return Evaluate<true>(map, beams, pose, -std::numeric_limits<double>::infinity());
}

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
  double current_score =
      Evaluate<false>(map, *beams, current, -std::numeric_limits<double>::infinity(), cache).score;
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
        current_score =
            Evaluate<false>(map, fine, current, -std::numeric_limits<double>::infinity(), cache)
                .score;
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
