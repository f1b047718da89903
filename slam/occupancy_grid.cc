#include "slam/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace doa::slam {

namespace {
constexpr std::size_t kTilesPerBlock = 64;
constexpr int kWindowMarginTiles = 4;
}  // namespace

const Cell OccupancyGrid::kUnknown{};

Tile* TilePool::Pop() {
  if (free_ == nullptr) Reserve(kTilesPerBlock);
  Tile* tile = free_;
  free_ = tile->next_free;
  tile->next_free = nullptr;
  tile->refs = 1;
  ++in_use_;
  return tile;
}

Tile* TilePool::Acquire() {
  Tile* tile = Pop();
  tile->cells.fill(Cell{});
  return tile;
}

Tile* TilePool::Clone(const Tile& source) {
  Tile* tile = Pop();
  tile->cells = source.cells;
  return tile;
}

void TilePool::Release(Tile* tile) {
  if (tile == nullptr) return;
  if (--tile->refs != 0) return;
  tile->next_free = free_;
  free_ = tile;
  --in_use_;
}

void TilePool::Reserve(std::size_t tiles) {
  const std::size_t spare = allocated_ - in_use_;
  if (spare >= tiles) return;
  const std::size_t count = std::max(tiles - spare, kTilesPerBlock);
  blocks_.emplace_back(count);
  for (Tile& tile : blocks_.back()) {
    tile.next_free = free_;
    free_ = &tile;
  }
  allocated_ += count;
}

OccupancyGrid::OccupancyGrid(TilePool& pool, double delta_m)
    : pool_(&pool), delta_m_(delta_m), inv_delta_(1.0 / delta_m), mean_unit_m_(delta_m / 65536.0) {}

OccupancyGrid::~OccupancyGrid() { ReleaseAll(); }

OccupancyGrid::OccupancyGrid(const OccupancyGrid& other)
    : pool_(other.pool_),
      delta_m_(other.delta_m_),
      inv_delta_(other.inv_delta_),
      mean_unit_m_(other.mean_unit_m_),
      window_(other.window_),
      tiles_(other.tiles_) {
  for (Tile* tile : tiles_) {
    if (tile != nullptr) ++tile->refs;
  }
}

OccupancyGrid& OccupancyGrid::operator=(const OccupancyGrid& other) {
  if (this == &other) return *this;
  // Take the new references before dropping the old ones: the two grids may share tiles.
  for (Tile* tile : other.tiles_) {
    if (tile != nullptr) ++tile->refs;
  }
  ReleaseAll();
  pool_ = other.pool_;
  delta_m_ = other.delta_m_;
  inv_delta_ = other.inv_delta_;
  mean_unit_m_ = other.mean_unit_m_;
  window_ = other.window_;
  tiles_.assign(other.tiles_.begin(), other.tiles_.end());
  return *this;
}

void OccupancyGrid::ReleaseAll() {
  for (Tile*& tile : tiles_) {
    pool_->Release(tile);
    tile = nullptr;
  }
}

TileWindow OccupancyGrid::WindowCovering(const TileWindow& current, int min_ix, int min_iy,
                                         int max_ix, int max_iy) {
  const int min_tx = min_ix >> kTileShift;
  const int min_ty = min_iy >> kTileShift;
  const int max_tx = max_ix >> kTileShift;
  const int max_ty = max_iy >> kTileShift;
  if (current.tiles_x > 0 && current.Contains(min_tx, min_ty) && current.Contains(max_tx, max_ty)) {
    return current;
  }
  int lo_x = min_tx - kWindowMarginTiles;
  int lo_y = min_ty - kWindowMarginTiles;
  int hi_x = max_tx + kWindowMarginTiles;
  int hi_y = max_ty + kWindowMarginTiles;
  if (current.tiles_x > 0) {
    lo_x = std::min(lo_x, current.min_tx);
    lo_y = std::min(lo_y, current.min_ty);
    hi_x = std::max(hi_x, current.min_tx + current.tiles_x - 1);
    hi_y = std::max(hi_y, current.min_ty + current.tiles_y - 1);
  }
  return TileWindow{lo_x, lo_y, hi_x - lo_x + 1, hi_y - lo_y + 1};
}

void OccupancyGrid::EnsureWindow(const TileWindow& window) {
  if (window == window_) return;
  std::vector<Tile*> tiles(
      static_cast<std::size_t>(window.tiles_x) * static_cast<std::size_t>(window.tiles_y), nullptr);
  for (int ty = window_.min_ty; ty < window_.min_ty + window_.tiles_y; ++ty) {
    for (int tx = window_.min_tx; tx < window_.min_tx + window_.tiles_x; ++tx) {
      Tile* tile = tiles_[window_.Index(tx, ty)];
      if (tile == nullptr) continue;
      if (window.Contains(tx, ty)) {
        tiles[window.Index(tx, ty)] = tile;
      } else {
        pool_->Release(tile);  // only when shrinking, which WindowCovering never asks for
      }
    }
  }
  tiles_.swap(tiles);
  window_ = window;
}

Tile* OccupancyGrid::MutableTile(int tx, int ty) {
  Tile*& tile = tiles_[window_.Index(tx, ty)];
  if (tile == nullptr) {
    tile = pool_->Acquire();
  } else if (tile->refs > 1) {
    Tile* copy = pool_->Clone(*tile);
    pool_->Release(tile);
    tile = copy;
  }
  return tile;
}

void OccupancyGrid::AddVisitsAlongRay(int x0, int y0, int x1, int y1) {
  const int dx = std::abs(x1 - x0);
  const int dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1;
  const int sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  int x = x0;
  int y = y0;
  int tile_x = x >> kTileShift;
  int tile_y = y >> kTileShift;
  Tile* tile = nullptr;
  while (x != x1 || y != y1) {
    if (tile == nullptr || (x >> kTileShift) != tile_x || (y >> kTileShift) != tile_y) {
      tile_x = x >> kTileShift;
      tile_y = y >> kTileShift;
      tile = MutableTile(tile_x, tile_y);
    }
    Touch(tile->cells[LocalIndex(x, y)]);
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
}

namespace {

// Amanatides & Woo's 4-connected traversal of the segment, calling touch(cell, t_entry) for every
// cell except the one holding its end (t_entry: the parameter at which the segment enters it).
template <typename TouchFn>
void TraverseSegment(double inv_delta, double x0_m, double y0_m, double x1_m, double y1_m, int x,
                     int y, int end_x, int end_y, TouchFn&& touch) {
  // In cell units with cell boundaries at the integers: cell i spans [i − ½, i + ½)·delta.
  const double u0 = x0_m * inv_delta + 0.5;
  const double v0 = y0_m * inv_delta + 0.5;
  const double du = (x1_m - x0_m) * inv_delta;
  const double dv = (y1_m - y0_m) * inv_delta;
  const int step_x = du > 0.0 ? 1 : -1;
  const int step_y = dv > 0.0 ? 1 : -1;
  constexpr double kNever = std::numeric_limits<double>::infinity();
  // Parameter t ∈ [0, 1] along the segment of the next vertical / horizontal boundary.
  double next_x = du != 0.0 ? (static_cast<double>(x + (step_x > 0 ? 1 : 0)) - u0) / du : kNever;
  double next_y = dv != 0.0 ? (static_cast<double>(y + (step_y > 0 ? 1 : 0)) - v0) / dv : kNever;
  const double step_tx = du != 0.0 ? std::abs(1.0 / du) : kNever;
  const double step_ty = dv != 0.0 ? std::abs(1.0 / dv) : kNever;
  // A 4-connected path from the first cell to the last has exactly this many steps; counting
  // them also bounds the loop whatever the rounding.
  int steps = std::abs(end_x - x) + std::abs(end_y - y);
  double t_entry = 0.0;
  for (; steps > 0; --steps) {
    touch(x, y, t_entry);
    if (next_x < next_y) {
      t_entry = next_x;
      x += step_x;
      next_x += step_tx;
    } else {
      t_entry = next_y;
      y += step_y;
      next_y += step_ty;
    }
  }
}

}  // namespace

void OccupancyGrid::AddVisitsAlongSegment(double x0_m, double y0_m, double x1_m, double y1_m,
                                          std::uint16_t weight) {
  int tile_x = 0;
  int tile_y = 0;
  Tile* tile = nullptr;
  TraverseSegment(
      inv_delta_, x0_m, y0_m, x1_m, y1_m, CellIndex(x0_m), CellIndex(y0_m), CellIndex(x1_m),
      CellIndex(y1_m), [&](int x, int y, double) {
        if (tile == nullptr || (x >> kTileShift) != tile_x || (y >> kTileShift) != tile_y) {
          tile_x = x >> kTileShift;
          tile_y = y >> kTileShift;
          tile = MutableTile(tile_x, tile_y);
        }
        Touch(tile->cells[LocalIndex(x, y)], weight);
      });
}

void OccupancyGrid::AddVisitsAlongSegment(double x0_m, double y0_m, double x1_m, double y1_m,
                                          const double* piece_end, const std::uint16_t* weight,
                                          int pieces) {
  int tile_x = 0;
  int tile_y = 0;
  Tile* tile = nullptr;
  int piece = 0;
  const int last = pieces - 1;
  TraverseSegment(
      inv_delta_, x0_m, y0_m, x1_m, y1_m, CellIndex(x0_m), CellIndex(y0_m), CellIndex(x1_m),
      CellIndex(y1_m), [&](int x, int y, double t_entry) {
        while (piece < last && t_entry >= piece_end[piece]) ++piece;
        if (tile == nullptr || (x >> kTileShift) != tile_x || (y >> kTileShift) != tile_y) {
          tile_x = x >> kTileShift;
          tile_y = y >> kTileShift;
          tile = MutableTile(tile_x, tile_y);
        }
        Touch(tile->cells[LocalIndex(x, y)], weight[piece]);
      });
}

void OccupancyGrid::AddHit(int ix, int iy, double x_m, double y_m) {
  AddHitToCell(MutableCell(ix, iy), ix, iy, x_m, y_m);
}

void OccupancyGrid::HitWriter::Add(int ix, int iy, double x_m, double y_m) {
  const int tx = ix >> kTileShift;
  const int ty = iy >> kTileShift;
  if (tile_ == nullptr || tx != tile_x_ || ty != tile_y_) {
    tile_x_ = tx;
    tile_y_ = ty;
    tile_ = map_.MutableTile(tx, ty);  // stays this grid's own tile for the rest of the run
  }
  map_.AddHitToCell(tile_->cells[LocalIndex(ix, iy)], ix, iy, x_m, y_m);
}

void OccupancyGrid::AddHitToCell(Cell& cell, int ix, int iy, double x_m, double y_m) const {
  Touch(cell);
  ++cell.hits;
  // Running mean of the hit points (GMapping keeps their sum; an offset mean fits 16 bits).
  const double dx = (x_m - CellCentre(ix)) / mean_unit_m_;
  const double dy = (y_m - CellCentre(iy)) / mean_unit_m_;
  const double n = static_cast<double>(cell.hits);
  const double mx = static_cast<double>(cell.mean_dx) + (dx - cell.mean_dx) / n;
  const double my = static_cast<double>(cell.mean_dy) + (dy - cell.mean_dy) / n;
  cell.mean_dx = static_cast<std::int16_t>(std::clamp(std::lround(mx), -32768L, 32767L));
  cell.mean_dy = static_cast<std::int16_t>(std::clamp(std::lround(my), -32768L, 32767L));
}

std::size_t OccupancyGrid::TileCount() const {
  return static_cast<std::size_t>(
      std::count_if(tiles_.begin(), tiles_.end(), [](const Tile* t) { return t != nullptr; }));
}

std::size_t OccupancyGrid::SharedTileCount() const {
  return static_cast<std::size_t>(std::count_if(
      tiles_.begin(), tiles_.end(), [](const Tile* t) { return t != nullptr && t->refs > 1; }));
}

bool OccupancyGrid::KnownBounds(int& min_ix, int& min_iy, int& max_ix, int& max_iy) const {
  bool any = false;
  for (int ty = window_.min_ty; ty < window_.min_ty + window_.tiles_y; ++ty) {
    for (int tx = window_.min_tx; tx < window_.min_tx + window_.tiles_x; ++tx) {
      const Tile* tile = tiles_[window_.Index(tx, ty)];
      if (tile == nullptr) continue;
      for (int cy = 0; cy < kTileSize; ++cy) {
        for (int cx = 0; cx < kTileSize; ++cx) {
          if (tile->cells[static_cast<std::size_t>((cy << kTileShift) | cx)].visits == 0) continue;
          const int ix = (tx << kTileShift) + cx;
          const int iy = (ty << kTileShift) + cy;
          if (!any) {
            min_ix = max_ix = ix;
            min_iy = max_iy = iy;
            any = true;
          }
          min_ix = std::min(min_ix, ix);
          max_ix = std::max(max_ix, ix);
          min_iy = std::min(min_iy, iy);
          max_iy = std::max(max_iy, iy);
        }
      }
    }
  }
  return any;
}

}  // namespace doa::slam
