#include "sim/ray_caster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace doa::sim {
namespace {

// Hits closer than this are the surface the ray starts on, not an obstacle in front of it.
constexpr double kMinHitDistance_m = 1e-9;

// Ray–segment intersection: solves origin + t·dir = a + u·(b − a) for t > 0, u ∈ [0, 1].
bool IntersectSegment(const Segment& s, Vec2 origin, Vec2 dir, double& t, Vec2& normal) {
  const Vec2 edge = s.b - s.a;
  const double denom = Cross(dir, edge);
  if (denom == 0.0) return false;  // parallel: a grazing ray sees no surface
  const Vec2 to_a = s.a - origin;
  t = Cross(to_a, edge) / denom;
  const double u = Cross(to_a, dir) / denom;
  if (t <= kMinHitDistance_m || u < 0.0 || u > 1.0) return false;
  const double length = std::hypot(edge.x, edge.y);
  normal = {-edge.y / length, edge.x / length};
  if (Dot(normal, dir) > 0.0) normal = -1.0 * normal;
  return true;
}

// Ray–circle intersection: the nearer root of |origin + t·dir − c|² = r² that is in front.
bool IntersectCircle(const Circle& c, Vec2 origin, Vec2 dir, double& t, Vec2& normal) {
  const Vec2 oc = origin - c.center;
  const double b = Dot(oc, dir);
  const double disc = b * b - (Dot(oc, oc) - c.radius_m * c.radius_m);
  if (disc < 0.0) return false;
  const double root = std::sqrt(disc);
  t = -b - root;
  if (t <= kMinHitDistance_m) t = -b + root;  // origin inside the circle: the far side
  if (t <= kMinHitDistance_m) return false;
  const Vec2 p = origin + t * dir;
  normal = (1.0 / c.radius_m) * (p - c.center);
  if (Dot(normal, dir) > 0.0) normal = -1.0 * normal;
  return true;
}

}  // namespace

RayCaster::RayCaster(const World& world, double cell_size_m)
    : world_(world), cell_size_m_(cell_size_m) {
  const Bounds bounds = world_.ComputeBounds();
  origin_ = {bounds.min.x - cell_size_m_, bounds.min.y - cell_size_m_};
  nx_ = static_cast<std::int32_t>(std::ceil((bounds.max.x - origin_.x) / cell_size_m_)) + 1;
  ny_ = static_cast<std::int32_t>(std::ceil((bounds.max.y - origin_.y) / cell_size_m_)) + 1;
  const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);

  // Each element goes into every cell its bounding box touches (conservative, exact results
  // come from the intersection tests).
  std::vector<std::vector<std::int32_t>> lists(cells);
  auto insert_box = [&](double x0, double y0, double x1, double y1, std::int32_t id) {
    const auto ix0 =
        static_cast<std::int32_t>(std::floor((std::min(x0, x1) - origin_.x) / cell_size_m_));
    const auto ix1 =
        static_cast<std::int32_t>(std::floor((std::max(x0, x1) - origin_.x) / cell_size_m_));
    const auto iy0 =
        static_cast<std::int32_t>(std::floor((std::min(y0, y1) - origin_.y) / cell_size_m_));
    const auto iy1 =
        static_cast<std::int32_t>(std::floor((std::max(y0, y1) - origin_.y) / cell_size_m_));
    for (std::int32_t iy = std::max(iy0, 0); iy <= std::min(iy1, ny_ - 1); ++iy) {
      for (std::int32_t ix = std::max(ix0, 0); ix <= std::min(ix1, nx_ - 1); ++ix) {
        lists[static_cast<std::size_t>(CellIndex(ix, iy))].push_back(id);
      }
    }
  };
  for (std::size_t i = 0; i < world_.segments.size(); ++i) {
    const Segment& s = world_.segments[i];
    insert_box(s.a.x, s.a.y, s.b.x, s.b.y, static_cast<std::int32_t>(i));
  }
  for (std::size_t i = 0; i < world_.circles.size(); ++i) {
    const Circle& c = world_.circles[i];
    insert_box(c.center.x - c.radius_m, c.center.y - c.radius_m, c.center.x + c.radius_m,
               c.center.y + c.radius_m, ~static_cast<std::int32_t>(i));
  }
  cell_begin_.reserve(cells + 1);
  for (const auto& list : lists) {
    cell_begin_.push_back(static_cast<std::int32_t>(elements_.size()));
    elements_.insert(elements_.end(), list.begin(), list.end());
  }
  cell_begin_.push_back(static_cast<std::int32_t>(elements_.size()));
}

void RayCaster::TestCell(std::int32_t cell, Vec2 origin, Vec2 dir, double max_t,
                         RayHit& best) const {
  const auto begin = static_cast<std::size_t>(cell_begin_[static_cast<std::size_t>(cell)]);
  const auto end = static_cast<std::size_t>(cell_begin_[static_cast<std::size_t>(cell) + 1]);
  for (std::size_t k = begin; k < end; ++k) {
    const std::int32_t id = elements_[k];
    double t = 0.0;
    Vec2 normal;
    const bool hit = id >= 0 ? IntersectSegment(world_.segments[static_cast<std::size_t>(id)],
                                                origin, dir, t, normal)
                             : IntersectCircle(world_.circles[static_cast<std::size_t>(~id)],
                                               origin, dir, t, normal);
    if (hit && t <= max_t && (!best.hit || t < best.range_m)) {
      best = {true, t, normal};
    }
  }
}

RayHit RayCaster::Cast(Vec2 origin, Vec2 dir, double max_range_m) const {
  RayHit best;
  const double grid_w = nx_ * cell_size_m_;
  const double grid_h = ny_ * cell_size_m_;
  // Clip the ray to the grid rectangle (slab method) so traversal starts inside it.
  double t_enter = 0.0;
  double t_exit = max_range_m;
  const double o[2] = {origin.x - origin_.x, origin.y - origin_.y};
  const double d[2] = {dir.x, dir.y};
  const double size[2] = {grid_w, grid_h};
  for (int axis = 0; axis < 2; ++axis) {
    if (d[axis] == 0.0) {
      if (o[axis] < 0.0 || o[axis] >= size[axis]) return best;
      continue;
    }
    double t0 = (0.0 - o[axis]) / d[axis];
    double t1 = (size[axis] - o[axis]) / d[axis];
    if (t0 > t1) std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
  }
  if (t_enter > t_exit) return best;

  const double px = o[0] + t_enter * d[0];
  const double py = o[1] + t_enter * d[1];
  std::int32_t ix =
      std::clamp(static_cast<std::int32_t>(std::floor(px / cell_size_m_)), 0, nx_ - 1);
  std::int32_t iy =
      std::clamp(static_cast<std::int32_t>(std::floor(py / cell_size_m_)), 0, ny_ - 1);
  const std::int32_t step_x = d[0] > 0 ? 1 : -1;
  const std::int32_t step_y = d[1] > 0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Ray parameter at which the next vertical / horizontal cell boundary is crossed.
  double t_max_x = kInf;
  double t_max_y = kInf;
  double t_delta_x = kInf;
  double t_delta_y = kInf;
  if (d[0] != 0.0) {
    const double next_x = (ix + (step_x > 0 ? 1 : 0)) * cell_size_m_;
    t_max_x = (next_x - o[0]) / d[0];
    t_delta_x = cell_size_m_ / std::abs(d[0]);
  }
  if (d[1] != 0.0) {
    const double next_y = (iy + (step_y > 0 ? 1 : 0)) * cell_size_m_;
    t_max_y = (next_y - o[1]) / d[1];
    t_delta_y = cell_size_m_ / std::abs(d[1]);
  }
  while (true) {
    TestCell(CellIndex(ix, iy), origin, dir, max_range_m, best);
    const double t_cell_exit = std::min(t_max_x, t_max_y);
    // An element may span several cells: a hit is final only once it lies inside the cells
    // already visited.
    if (best.hit && best.range_m <= t_cell_exit) return best;
    if (t_cell_exit > t_exit) return best;
    if (t_max_x < t_max_y) {
      ix += step_x;
      t_max_x += t_delta_x;
      if (ix < 0 || ix >= nx_) return best;
    } else {
      iy += step_y;
      t_max_y += t_delta_y;
      if (iy < 0 || iy >= ny_) return best;
    }
  }
}

}  // namespace doa::sim
