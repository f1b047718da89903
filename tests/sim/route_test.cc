#include "sim/route.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace doa::sim {
namespace {

constexpr double kPi = std::numbers::pi;

RouteSpec Square(double corner_radius_m) {
  RouteSpec spec;
  spec.waypoints = {{0, 0}, {4, 0}, {4, 3}, {0, 3}, {0, 0}};
  spec.limits.corner_radius_m = corner_radius_m;
  return spec;
}

TEST(RouteTest, StartsAndEndsAtRestOnTheWaypoints) {
  for (const double radius : {0.0, 0.5}) {
    auto route = Route::Plan(Square(radius));
    ASSERT_TRUE(route.ok()) << route.error().message;
    const KinematicState start = route->StateAt(0.0);
    EXPECT_DOUBLE_EQ(start.pose.x_m, 0.0);
    EXPECT_DOUBLE_EQ(start.pose.y_m, 0.0);
    EXPECT_DOUBLE_EQ(start.linear_velocity_mps, 0.0);
    const KinematicState end = route->StateAt(route->duration_s());
    EXPECT_NEAR(end.pose.x_m, 0.0, 1e-9);
    EXPECT_NEAR(end.pose.y_m, 0.0, 1e-9);
    EXPECT_DOUBLE_EQ(end.linear_velocity_mps, 0.0);
    // Three corners turned left, 3π/2 in total (no turn back to the start heading).
    EXPECT_NEAR(end.turned_rad, 1.5 * kPi, 1e-9);
  }
}

TEST(RouteTest, LengthOfSquareWithAndWithoutArcs) {
  auto sharp = Route::Plan(Square(0.0));
  ASSERT_TRUE(sharp.ok());
  EXPECT_NEAR(sharp->length_m(), 14.0, 1e-9);
  auto round = Route::Plan(Square(0.5));
  ASSERT_TRUE(round.ok());
  // Each of the three corners replaces 2·R of straight line by a quarter circle.
  EXPECT_NEAR(round->length_m(), 14.0 - 3 * (2 * 0.5 - kPi / 2 * 0.5), 1e-9);
}

// The pose moves as its velocities say, and never faster than the limits.
TEST(RouteTest, PoseFollowsVelocitiesWithinLimits) {
  RouteSpec spec = Square(0.6);
  spec.limits.speed_mps = 0.3;
  auto route = Route::Plan(spec);
  ASSERT_TRUE(route.ok());
  const double dt = 1e-3;
  double integrated_distance = 0.0;
  for (double t = 0.0; t + dt <= route->duration_s(); t += dt) {
    const KinematicState a = route->StateAt(t);
    const KinematicState b = route->StateAt(t + dt);
    ASSERT_LE(a.linear_velocity_mps, 0.3 + 1e-12);
    ASSERT_LE(std::abs(a.angular_velocity_radps), spec.limits.angular_speed_radps + 1e-12);
    const double moved = std::hypot(b.pose.x_m - a.pose.x_m, b.pose.y_m - a.pose.y_m);
    const double mean_v = 0.5 * (a.linear_velocity_mps + b.linear_velocity_mps);
    ASSERT_NEAR(moved, mean_v * dt, 2e-6) << "t=" << t;
    // Heading matches the direction of motion while moving (no sideways slip in the truth).
    if (moved > 1e-5) {
      const double course = std::atan2(b.pose.y_m - a.pose.y_m, b.pose.x_m - a.pose.x_m);
      ASSERT_NEAR(NormalizeAngleRad(course - a.pose.yaw_rad), 0.0, 2e-3) << "t=" << t;
    }
    const double turned = NormalizeAngleRad(b.pose.yaw_rad - a.pose.yaw_rad);
    ASSERT_NEAR(b.turned_rad - a.turned_rad, turned, 1e-9);
    integrated_distance += moved;
  }
  EXPECT_NEAR(integrated_distance, route->length_m(), 1e-3);
  EXPECT_NEAR(route->StateAt(route->duration_s()).distance_m, route->length_m(), 1e-9);
}

TEST(RouteTest, TurnsInPlaceToStartAndFinalYaw) {
  RouteSpec spec;
  spec.waypoints = {{0, 0}, {2, 0}};
  spec.start_yaw_rad = kPi / 2;
  spec.final_yaw_rad = -kPi / 2;
  spec.start_dwell_s = 0.0;
  auto route = Route::Plan(spec);
  ASSERT_TRUE(route.ok());
  EXPECT_NEAR(route->StateAt(0.0).pose.yaw_rad, kPi / 2, 1e-12);
  EXPECT_NEAR(route->StateAt(route->duration_s()).pose.yaw_rad, -kPi / 2, 1e-12);
  EXPECT_NEAR(route->StateAt(route->duration_s()).turned_rad, -kPi, 1e-12);
}

TEST(RouteTest, LapsRepeatAClosedRoute) {
  RouteSpec spec = Square(0.0);
  auto one = Route::Plan(spec);
  spec.laps = 2;
  auto two = Route::Plan(spec);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_NEAR(two->length_m(), 2 * one->length_m(), 1e-9);
  EXPECT_NEAR(two->StateAt(two->duration_s()).turned_rad, 3.5 * kPi, 1e-9);
  spec.waypoints.pop_back();  // no longer closed
  EXPECT_FALSE(Route::Plan(spec).ok());
}

TEST(RouteTest, RejectsBadSpecsNamingTheField) {
  RouteSpec spec = Square(0.0);
  spec.limits.speed_mps = 0.0;
  auto r1 = Route::Plan(spec);
  ASSERT_FALSE(r1.ok());
  EXPECT_NE(r1.error().message.find("speed_mps"), std::string::npos);
  spec = Square(0.1);  // 0.3 m/s on a 0.1 m radius needs 3 rad/s
  auto r2 = Route::Plan(spec);
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.error().message.find("corner_radius_m"), std::string::npos);
  spec = Square(0.0);
  spec.waypoints = {{1, 1}};
  EXPECT_FALSE(Route::Plan(spec).ok());
  spec.waypoints = {{1, 1}, {1, 1}};
  auto r3 = Route::Plan(spec);
  ASSERT_FALSE(r3.ok());
  EXPECT_NE(r3.error().message.find("coincide"), std::string::npos);
}

}  // namespace
}  // namespace doa::sim
