// One particle's occupancy map: square tiles of 16×16 cells shared copy-on-write between
// particles (a resampled copy shares every tile with its parent; a tile is cloned only when one
// of its owners writes to it), so memory grows with the area that particles disagree on, not
// with particles × map size. Tiles come from a pool and are recycled, so after warm-up writing
// a map does not allocate. Cell (i, j) is centred at (i·delta, j·delta) like GMapping's grid.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace doa::slam {

// What the scan matcher needs per cell (GMapping's PointAccumulator): hits n, visits v and the
// mean hit point, here as an offset from the cell centre in 1/65536 of a cell (sub-µm at 5 cm).
// Occupancy = n / v; a never-visited cell is unknown. Counts saturate by halving both, which
// keeps the ratio and the mean.
struct Cell {
  std::int16_t mean_dx = 0;
  std::int16_t mean_dy = 0;
  std::uint16_t hits = 0;
  std::uint16_t visits = 0;

  // occupancy > 0.1 (GMapping's fullness threshold), exactly as n / v > 0.1 in doubles.
  // (hits ≤ visits, so a never-visited cell is not occupied.)
  bool IsOccupied() const { return 10U * hits > visits; }
  // occupancy < 0.1 or unknown (GMapping reads an unknown cell as −1).
  bool IsFreeOrUnknown() const { return visits == 0 || 10U * hits < visits; }
};

inline constexpr int kTileShift = 4;
inline constexpr int kTileSize = 1 << kTileShift;  // cells per tile side
inline constexpr int kTileMask = kTileSize - 1;

struct Tile {
  // Row-major cells, plus one guard cell (never written, always unknown) after the last row:
  // the score kernel reads four cells from a row start (slam/score_kernel.h).
  std::array<Cell, kTileSize * kTileSize + 1> cells{};
  std::uint32_t refs = 0;
  Tile* next_free = nullptr;
};

// Owns every tile of every particle; hands out zeroed or cloned tiles and takes them back when
// their last owner lets go. Single-threaded: only the filter's own thread writes maps.
class TilePool {
 public:
  TilePool() = default;
  TilePool(const TilePool&) = delete;
  TilePool& operator=(const TilePool&) = delete;

  Tile* Acquire();                  // zeroed, refs = 1
  Tile* Clone(const Tile& source);  // copy of the cells, refs = 1
  void Release(Tile* tile);         // refs − 1; back to the free list at 0
  void Reserve(std::size_t tiles);  // pre-allocates so later writes do not allocate

  std::size_t TilesInUse() const { return in_use_; }
  std::size_t TilesAllocated() const { return allocated_; }

 private:
  Tile* Pop();
  std::vector<std::vector<Tile>> blocks_;
  Tile* free_ = nullptr;
  std::size_t in_use_ = 0;
  std::size_t allocated_ = 0;
};

// The tile window shared by all particles: tiles [min_tx, min_tx + tiles_x) × [min_ty, ...).
struct TileWindow {
  int min_tx = 0;
  int min_ty = 0;
  int tiles_x = 0;
  int tiles_y = 0;

  bool Contains(int tx, int ty) const {
    return static_cast<unsigned>(tx - min_tx) < static_cast<unsigned>(tiles_x) &&
           static_cast<unsigned>(ty - min_ty) < static_cast<unsigned>(tiles_y);
  }
  std::size_t Index(int tx, int ty) const {
    return static_cast<std::size_t>(ty - min_ty) * static_cast<std::size_t>(tiles_x) +
           static_cast<std::size_t>(tx - min_tx);
  }
  friend bool operator==(const TileWindow&, const TileWindow&) = default;
};

class OccupancyGrid {
 public:
  OccupancyGrid(TilePool& pool, double delta_m);
  ~OccupancyGrid();
  // Copying shares every tile (copy-on-write).
  OccupancyGrid(const OccupancyGrid& other);
  OccupancyGrid& operator=(const OccupancyGrid& other);
  OccupancyGrid(OccupancyGrid&&) = delete;
  OccupancyGrid& operator=(OccupancyGrid&&) = delete;

  double delta_m() const { return delta_m_; }
  double inv_delta() const { return inv_delta_; }
  const TileWindow& window() const { return window_; }

  // World → cell index (round to the nearest cell centre). Valid for |x| < 50 km at 5 cm.
  int CellIndex(double world_m) const {
    return static_cast<int>(world_m * inv_delta_ + kIndexBias) - kIndexBiasInt;
  }
  double CellCentre(int index) const { return static_cast<double>(index) * delta_m_; }

  // Read access: an unknown cell for anything outside the map. Never allocates.
  const Cell& At(int ix, int iy) const {
    const int tx = ix >> kTileShift;
    const int ty = iy >> kTileShift;
    if (!window_.Contains(tx, ty)) return kUnknown;
    const Tile* tile = tiles_[window_.Index(tx, ty)];
    if (tile == nullptr) return kUnknown;
    return tile
        ->cells[static_cast<std::size_t>(((iy & kTileMask) << kTileShift) | (ix & kTileMask))];
  }
  // The tile holding a cell, nullptr when unknown; with LocalIndex() a fast path for lookups
  // that stay inside one tile.
  const Tile* TileFor(int ix, int iy) const {
    const int tx = ix >> kTileShift;
    const int ty = iy >> kTileShift;
    return window_.Contains(tx, ty) ? tiles_[window_.Index(tx, ty)] : nullptr;
  }
  static std::size_t LocalIndex(int ix, int iy) {
    return static_cast<std::size_t>(((iy & kTileMask) << kTileShift) | (ix & kTileMask));
  }
  // Mean hit point of a cell, world metres.
  double MeanX(int ix, const Cell& cell) const {
    return CellCentre(ix) + static_cast<double>(cell.mean_dx) * mean_unit_m_;
  }
  double MeanY(int iy, const Cell& cell) const {
    return CellCentre(iy) + static_cast<double>(cell.mean_dy) * mean_unit_m_;
  }

  // Grows the tile window (for this grid only) so cells [min, max] are inside; a growth step
  // adds margin so it is rare. Existing tiles keep their place.
  void EnsureWindow(const TileWindow& window);
  // The window that covers cells [min_ix, max_ix] × [min_iy, max_iy] with a margin.
  static TileWindow WindowCovering(const TileWindow& current, int min_ix, int min_iy, int max_ix,
                                   int max_iy);

  // Write access (clones a shared tile first, creates a missing one). The window must already
  // contain the cell (EnsureWindow).
  void AddVisit(int ix, int iy) { Touch(MutableCell(ix, iy)); }
  // A visit for every cell of the Bresenham line from (x0, y0) to (x1, y1) except the last
  // (GMapping's gridLine minus its end point), fetching each tile once per run of cells in it.
  void AddVisitsAlongRay(int x0, int y0, int x1, int y1);
  // A visit for every cell the segment from (x0_m, y0_m) to (x1_m, y1_m) passes through except
  // the one holding its end (Amanatides & Woo's traversal, 4-connected): exact where the
  // Bresenham line between cell centres can miss a cell by rounding both ends. The thinned rays
  // of slam/scan_registration.h start between the sensor and the wall and need that. Each cell
  // gets `weight` visits: a thinned ray stands for the untraced rays beside it.
  void AddVisitsAlongSegment(double x0_m, double y0_m, double x1_m, double y1_m,
                             std::uint16_t weight = 1);
  // The same traversal with a weight that changes along the segment: a cell whose entry point
  // lies at parameter t ∈ [0, 1) gets weight[p] visits for the first piece p with t < piece_end[p]
  // (piece_end ascending; the last piece takes the rest). One traversal instead of one per piece.
  void AddVisitsAlongSegment(double x0_m, double y0_m, double x1_m, double y1_m,
                             const double* piece_end, const std::uint16_t* weight, int pieces);
  void AddHit(int ix, int iy, double x_m, double y_m);
  // AddHit for a run of hits in scan order: consecutive hits mostly fall in one tile, which is
  // looked up (and made this grid's own) once per run instead of once per hit.
  class HitWriter {
   public:
    explicit HitWriter(OccupancyGrid& map) : map_(map) {}
    void Add(int ix, int iy, double x_m, double y_m);

   private:
    OccupancyGrid& map_;
    int tile_x_ = 0;
    int tile_y_ = 0;
    Tile* tile_ = nullptr;
  };
  // Overwrites one cell (a saved map restored, daemon/resume_state.h). The window must
  // already contain the cell (EnsureWindow).
  void SetCell(int ix, int iy, const Cell& cell) { MutableCell(ix, iy) = cell; }

  // How many tiles this grid points at, and how many of them it shares with another grid.
  std::size_t TileCount() const;
  std::size_t SharedTileCount() const;
  const Tile* TileAt(int tx, int ty) const {
    return window_.Contains(tx, ty) ? tiles_[window_.Index(tx, ty)] : nullptr;
  }

  // Bounding box of the known cells (visits > 0); false when the map is empty.
  bool KnownBounds(int& min_ix, int& min_iy, int& max_ix, int& max_iy) const;

 private:
  static constexpr double kIndexBias = 1048576.5;  // 2^20 cells + 0.5: truncation = round
  static constexpr int kIndexBiasInt = 1048576;
  static const Cell kUnknown;

  Cell& MutableCell(int ix, int iy) {
    return MutableTile(ix >> kTileShift, iy >> kTileShift)->cells[LocalIndex(ix, iy)];
  }
  Tile* MutableTile(int tx, int ty);
  void AddHitToCell(Cell& cell, int ix, int iy, double x_m, double y_m) const;
  static void Touch(Cell& cell) { Touch(cell, 1); }
  static void Touch(Cell& cell, std::uint16_t weight) {
    while (cell.visits > 0xFFFF - weight) {
      // Halving both keeps the occupancy ratio; the mean stays as it is.
      cell.visits = static_cast<std::uint16_t>(cell.visits / 2);
      cell.hits = static_cast<std::uint16_t>(cell.hits / 2);
    }
    cell.visits = static_cast<std::uint16_t>(cell.visits + weight);
  }
  void ReleaseAll();

  TilePool* pool_;
  double delta_m_;
  double inv_delta_;
  double mean_unit_m_;
  TileWindow window_;
  std::vector<Tile*> tiles_;
};

}  // namespace doa::slam
