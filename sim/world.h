// A 2D world for the simulator: walls as line segments and round obstacles (pillars), loaded
// from a small line-oriented text format (documented in sim/README.md, "World files").
#pragma once

#include <string>
#include <vector>

#include "common/result.h"

namespace doa::sim {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
  friend bool operator==(const Vec2&, const Vec2&) = default;
};

inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double Cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

struct Segment {
  Vec2 a;
  Vec2 b;
};

struct Circle {
  Vec2 center;
  double radius_m = 0.0;
};

struct Bounds {
  Vec2 min{0.0, 0.0};
  Vec2 max{0.0, 0.0};
};

struct World {
  std::vector<Segment> segments;
  std::vector<Circle> circles;

  // Axis-aligned box around every element; {0,0}-{0,0} for an empty world.
  Bounds ComputeBounds() const;
};

// Parses the world text; `source_name` prefixes error messages ("office.world:12: ...").
Result<World> ParseWorld(const std::string& text, const std::string& source_name);
Result<World> LoadWorldFile(const std::string& path);

}  // namespace doa::sim
