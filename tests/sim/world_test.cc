#include "sim/world.h"

#include <gtest/gtest.h>

#include <cmath>

namespace doa::sim {
namespace {

TEST(WorldTest, ParsesEveryElementKind) {
  const std::string text =
      "# a room\n"
      "wall 0 0 10 0   # south wall\n"
      "polyline 10 0 10 5 0 5\n"
      "polygon 2 2 3 2 3 3\n"
      "box 5 2.5 1 0.5 90\n"
      "\n"
      "circle 8 3 0.25\n";
  auto world = ParseWorld(text, "room.world");
  ASSERT_TRUE(world.ok()) << world.error().message;
  // 1 wall + 2 polyline segments + 3 polygon edges + 4 box edges.
  EXPECT_EQ(world->segments.size(), 10U);
  ASSERT_EQ(world->circles.size(), 1U);
  EXPECT_DOUBLE_EQ(world->circles[0].radius_m, 0.25);
  // The rotated box: 1 m along y, 0.5 m along x.
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (std::size_t i = 6; i < 10; ++i) {
    for (const Vec2 p : {world->segments[i].a, world->segments[i].b}) {
      min_x = std::min(min_x, p.x);
      max_x = std::max(max_x, p.x);
      min_y = std::min(min_y, p.y);
      max_y = std::max(max_y, p.y);
    }
  }
  EXPECT_NEAR(max_x - min_x, 0.5, 1e-12);
  EXPECT_NEAR(max_y - min_y, 1.0, 1e-12);
  const Bounds b = world->ComputeBounds();
  EXPECT_DOUBLE_EQ(b.min.x, 0.0);
  EXPECT_DOUBLE_EQ(b.max.x, 10.0);
  EXPECT_DOUBLE_EQ(b.max.y, 5.0);
}

struct BadLine {
  const char* text;
  const char* expected;
};

class WorldErrorTest : public ::testing::TestWithParam<BadLine> {};

TEST_P(WorldErrorTest, RejectsWithLineNumber) {
  const std::string text = std::string("wall 0 0 1 0\n# ok\n") + GetParam().text + "\n";
  auto world = ParseWorld(text, "bad.world");
  ASSERT_FALSE(world.ok());
  EXPECT_NE(world.error().message.find("bad.world:3: "), std::string::npos)
      << world.error().message;
  EXPECT_NE(world.error().message.find(GetParam().expected), std::string::npos)
      << world.error().message;
}

INSTANTIATE_TEST_SUITE_P(Malformed, WorldErrorTest,
                         ::testing::Values(BadLine{"door 1 2 3 4", "unknown element 'door'"},
                                           BadLine{"wall 1 2 3", "needs 4 numbers"},
                                           BadLine{"wall 1 2 3 x", "'x' is not a finite number"},
                                           BadLine{"wall 1 2 3 nan", "not a finite number"},
                                           BadLine{"wall 1 1 1 1", "zero-length wall"},
                                           BadLine{"polyline 0 0 1", "x y pairs"},
                                           BadLine{"polygon 0 0 1 1", "at least 3 points"},
                                           BadLine{"box 0 0 -1 2", "width and height must be > 0"},
                                           BadLine{"circle 0 0 0", "radius must be > 0"},
                                           BadLine{"circle 0 0", "needs 3 numbers"}));

TEST(WorldTest, EmptyWorldIsAnError) {
  auto world = ParseWorld("# nothing\n\n", "empty.world");
  ASSERT_FALSE(world.ok());
  EXPECT_NE(world.error().message.find("no walls"), std::string::npos);
}

TEST(WorldTest, MissingFileIsAnError) {
  auto world = LoadWorldFile("/nonexistent/dir/x.world");
  ASSERT_FALSE(world.ok());
  EXPECT_NE(world.error().message.find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace doa::sim
