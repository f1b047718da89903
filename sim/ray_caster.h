// Exact ray casting against a World, accelerated by a uniform grid of element lists walked with
// the Amanatides–Woo traversal, so a 1667-beam revolution costs microseconds, not milliseconds.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/world.h"

namespace doa::sim {

struct RayHit {
  bool hit = false;
  double range_m = 0.0;  // distance from the origin to the first surface along the ray
  Vec2 normal;           // unit surface normal at the hit, facing the ray (Dot(normal, dir) <= 0)
};

class RayCaster {
 public:
  // cell_size_m trades memory for elements tested per cell; 1 m suits rooms and corridors.
  explicit RayCaster(const World& world, double cell_size_m = 1.0);

  // First surface hit by the ray origin + t·dir for 0 < t <= max_range_m; dir must be unit length.
  // Rays starting outside the grid are handled (they are clipped to it).
  RayHit Cast(Vec2 origin, Vec2 dir, double max_range_m) const;

  const World& world() const { return world_; }

 private:
  void TestCell(std::int32_t cell, Vec2 origin, Vec2 dir, double max_t, RayHit& best) const;
  std::int32_t CellIndex(std::int32_t ix, std::int32_t iy) const { return iy * nx_ + ix; }

  World world_;
  double cell_size_m_;
  Vec2 origin_;  // lower-left corner of the grid
  std::int32_t nx_ = 0;
  std::int32_t ny_ = 0;
  // Compressed element lists: cell c holds elements_[cell_begin_[c] .. cell_begin_[c + 1]);
  // values >= 0 are segment indices, negative values are ~circle index.
  std::vector<std::int32_t> cell_begin_;
  std::vector<std::int32_t> elements_;
};

}  // namespace doa::sim
