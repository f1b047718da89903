#include "sim/ray_caster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace doa::sim {
namespace {

World Room() {
  auto world = ParseWorld(
      "polygon 0 0 10 0 10 6 0 6\n"
      "circle 7 3 0.5\n",
      "room");
  EXPECT_TRUE(world.ok());
  return *world;
}

Vec2 Direction(double yaw_rad) { return {std::cos(yaw_rad), std::sin(yaw_rad)}; }

TEST(RayCasterTest, ExactRangesToWallsAndCircles) {
  const RayCaster caster(Room());
  const Vec2 origin{2.0, 3.0};
  RayHit east = caster.Cast(origin, Direction(0.0), 30.0);  // hits the pillar at x = 6.5
  ASSERT_TRUE(east.hit);
  EXPECT_DOUBLE_EQ(east.range_m, 4.5);
  EXPECT_NEAR(east.normal.x, -1.0, 1e-15);
  RayHit west = caster.Cast(origin, Direction(std::numbers::pi), 30.0);
  ASSERT_TRUE(west.hit);
  EXPECT_DOUBLE_EQ(west.range_m, 2.0);
  EXPECT_NEAR(west.normal.x, 1.0, 1e-15);
  RayHit north = caster.Cast(origin, Direction(std::numbers::pi / 2), 30.0);
  ASSERT_TRUE(north.hit);
  EXPECT_NEAR(north.range_m, 3.0, 1e-15);
  EXPECT_NEAR(north.normal.y, -1.0, 1e-15);
  // A 45° ray from (1, 0.5) passes the pillar and hits y = 6 at x = 6.5.
  RayHit diagonal = caster.Cast({1.0, 0.5}, Direction(std::numbers::pi / 4), 30.0);
  ASSERT_TRUE(diagonal.hit);
  EXPECT_NEAR(diagonal.range_m, 5.5 * std::sqrt(2.0), 1e-12);
  // Tangent-side hit on the pillar: from (4, 0.5) at 45° the ray meets it at (6.5, 3).
  RayHit pillar = caster.Cast({4.0, 0.5}, Direction(std::numbers::pi / 4), 30.0);
  ASSERT_TRUE(pillar.hit);
  EXPECT_NEAR(pillar.range_m, 2.5 * std::sqrt(2.0), 1e-12);
}

TEST(RayCasterTest, MaxRangeAndMisses) {
  const RayCaster caster(Room());
  EXPECT_FALSE(caster.Cast({2.0, 3.0}, Direction(std::numbers::pi), 1.9).hit);
  EXPECT_TRUE(caster.Cast({2.0, 3.0}, Direction(std::numbers::pi), 2.0).hit);
  // From outside the room, pointing away from it.
  EXPECT_FALSE(caster.Cast({-5.0, 3.0}, Direction(std::numbers::pi), 100.0).hit);
  // From outside, pointing at it: the outer face of the west wall.
  RayHit outside = caster.Cast({-5.0, 3.0}, Direction(0.0), 100.0);
  ASSERT_TRUE(outside.hit);
  EXPECT_DOUBLE_EQ(outside.range_m, 5.0);
  EXPECT_NEAR(outside.normal.x, -1.0, 1e-15);
}

// Brute force over every element: the grid traversal must find exactly the same first hit.
RayHit BruteForce(const World& world, Vec2 origin, Vec2 dir, double max_range) {
  const RayCaster single_cell(world, 1e6);  // one huge cell: every element tested
  return single_cell.Cast(origin, dir, max_range);
}

TEST(RayCasterTest, GridMatchesBruteForceOnRandomWorld) {
  std::mt19937 prng(42);
  std::uniform_real_distribution<double> coord(0.0, 30.0);
  std::uniform_real_distribution<double> small(0.05, 1.0);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  World world;
  for (int i = 0; i < 200; ++i) {
    const Vec2 a{coord(prng), coord(prng)};
    const double yaw = angle(prng);
    const double length = 4.0 * small(prng);
    world.segments.push_back({a, a + length * Direction(yaw)});
  }
  for (int i = 0; i < 30; ++i)
    world.circles.push_back({{coord(prng), coord(prng)}, small(prng) * 0.5});
  const RayCaster caster(world, 1.0);
  int hits = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vec2 origin{coord(prng), coord(prng)};
    const Vec2 dir = Direction(angle(prng));
    const RayHit fast = caster.Cast(origin, dir, 25.0);
    const RayHit slow = BruteForce(world, origin, dir, 25.0);
    ASSERT_EQ(fast.hit, slow.hit) << "ray " << i;
    if (fast.hit) {
      ++hits;
      EXPECT_DOUBLE_EQ(fast.range_m, slow.range_m) << "ray " << i;
      EXPECT_DOUBLE_EQ(fast.normal.x, slow.normal.x);
      EXPECT_DOUBLE_EQ(fast.normal.y, slow.normal.y);
    }
  }
  EXPECT_GT(hits, 2500);  // the comparison exercised hits, not only misses
}

}  // namespace
}  // namespace doa::sim
