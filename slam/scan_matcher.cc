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

// The score loop of both search kernels (GMapping's score() and likelihoodAndScore()): per beam,
// nearest_d2(b) is the squared distance (float or double) from its endpoint to the nearest mean
// hit point of its search window, +∞ when there is none, in units where d2 · score_scale is the
// score's exponent d²/σ and d2 · likelihood_scale the likelihood's d²/lsigma. The kernels differ in
// arithmetic (float cells with NEON vs double metres with the free-cell check), the sums do not.
// Without the likelihood it stops once it cannot exceed `threshold`.
// Forced inline, with the kernels' lambdas: left to GCC -O2 they became a call per beam, 4.6 %
// more instructions per update (callgrind, doa-slam-update-probe selection).
template <bool kWithLikelihood, class NearestD2>
[[gnu::always_inline]] inline ScoreAndLikelihood ScoreLoop(std::uint32_t count, double threshold,
                                                           double score_scale,
                                                           double likelihood_scale, double no_hit,
                                                           NearestD2& nearest_d2) {
  double score = 0.0;
  double likelihood = 0.0;
  std::uint32_t matched = 0;
  ScoreAndLikelihood result;
  for (std::uint32_t b = 0; b < count; ++b) {
    // Every beam adds at most exp(0) = 1 to the score: once even all the remaining beams could
    // not lift it above `threshold`, the caller (which only compares) has its answer.
    if (!kWithLikelihood && (b & (kCutoffStride - 1)) == 0 &&
        score + static_cast<double>(count - b) <= threshold) {
      result.score = score;
      result.matched = matched;
      result.complete = false;
      return result;
    }
    // float or double, as the kernel computes it: widened (exactly) only for a found beam.
    const auto d2 = nearest_d2(b);
    const bool found = d2 < std::numeric_limits<decltype(d2)>::infinity();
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

void BeamSet::Add(const LaserScan& scan, std::uint32_t scan_index, double free_back_m,
                  double cell_size_m) {
  const double r = static_cast<double>(scan.range_m[scan_index]);
  const double a = static_cast<double>(scan.angle_rad[scan_index]);
  const double c = std::cos(a);
  const double s = std::sin(a);
  const std::uint32_t k = count++;
  hit_x[k] = r * c;
  hit_y[k] = r * s;
  free_x[k] = (r - free_back_m) * c;
  free_y[k] = (r - free_back_m) * s;
  SetHitCells(k, cell_size_m);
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
    out.Add(scan, i, free_back_m, delta_m);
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
  // internal::NearestD2 (NEON on aarch64), in cell units.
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
  Cell gather[12];  // a window across tiles, when there is no cache
  auto nearest_d2 = [&](std::uint32_t b) __attribute__((always_inline)) {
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
    return d2;  // float: internal::kNoMatchD2 (+∞) when there is no match
  };
  // d2 is in cells²: the exponent d²/σ is d2 · delta² / σ.
  const double cell_area = map.delta_m() * map.delta_m();
  return ScoreLoop<kWithLikelihood>(beams.count, threshold, cell_area * inv_sigma_,
                                    cell_area * inv_lsigma_, -0.5 * inv_lsigma_, nearest_d2);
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
  auto nearest_d2 = [&](std::uint32_t b) __attribute__((always_inline)) {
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
    return best_d2;
  };
  // d2 is in m².
  return ScoreLoop<kWithLikelihood>(beams.count, threshold, inv_sigma_, inv_lsigma_,
                                    -0.5 * inv_lsigma_, nearest_d2);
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

double ScanMatcher::CachedScore(const OccupancyGrid& map, const BeamSet& beams, const Pose2D& pose,
                                WindowCache* cache) const {
  return Evaluate<false>(map, beams, pose, -std::numeric_limits<double>::infinity(), cache).score;
}

}  // namespace doa::slam
