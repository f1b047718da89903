#include "nn/train/episode_route.h"

#include <gtest/gtest.h>

namespace doa::train {
namespace {

sim::RouteSpec LShape() {
  sim::RouteSpec r;
  r.waypoints = {{0.0, 0.0}, {10.0, 0.0}, {10.0, 5.0}};
  return r;
}

TEST(EpisodeRouteTest, LengthCountsEveryLap) {
  EXPECT_DOUBLE_EQ(RoutePolylineLength(LShape()), 15.0);
  sim::RouteSpec loop;
  loop.waypoints = {{0.0, 0.0}, {4.0, 0.0}, {4.0, 3.0}, {0.0, 0.0}};
  loop.laps = 2;
  EXPECT_DOUBLE_EQ(RoutePolylineLength(loop), 24.0);
}

TEST(EpisodeRouteTest, SliceStartsInsideALegAndKeepsTheCorner) {
  auto piece = SliceRoute(LShape(), 7.5, 5.0);
  ASSERT_TRUE(piece.ok()) << piece.error().message;
  ASSERT_EQ(piece->waypoints.size(), 3U);
  EXPECT_DOUBLE_EQ(piece->waypoints[0].x, 7.5);
  EXPECT_DOUBLE_EQ(piece->waypoints[1].x, 10.0);
  EXPECT_DOUBLE_EQ(piece->waypoints[2].y, 2.5);
  EXPECT_DOUBLE_EQ(RoutePolylineLength(*piece), 5.0);
  EXPECT_FALSE(piece->start_yaw_rad.has_value());
  EXPECT_TRUE(sim::Route::Plan(*piece).ok());
}

TEST(EpisodeRouteTest, SliceStopsAtTheRouteEnd) {
  auto piece = SliceRoute(LShape(), 12.0, 50.0);
  ASSERT_TRUE(piece.ok());
  EXPECT_DOUBLE_EQ(RoutePolylineLength(*piece), 3.0);
  auto whole = SliceRoute(LShape(), 0.0, 100.0);
  ASSERT_TRUE(whole.ok());
  EXPECT_EQ(whole->waypoints.size(), 3U);
}

TEST(EpisodeRouteTest, RejectsAStartOutsideTheRoute) {
  EXPECT_FALSE(SliceRoute(LShape(), -1.0, 5.0).ok());
  auto past = SliceRoute(LShape(), 15.0, 5.0);
  ASSERT_FALSE(past.ok());
  EXPECT_NE(past.error().message.find("outside the route"), std::string::npos);
}

}  // namespace
}  // namespace doa::train
