#include "sim/scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace doa::sim {
namespace {

double DistanceToSegment(Vec2 p, const Segment& s) {
  const Vec2 ab = s.b - s.a;
  const double t = std::clamp(Dot(p - s.a, ab) / Dot(ab, ab), 0.0, 1.0);
  const Vec2 d = p - (s.a + t * ab);
  return std::hypot(d.x, d.y);
}

double Clearance(const World& world, Vec2 p) {
  double best = 1e9;
  for (const Segment& s : world.segments) best = std::min(best, DistanceToSegment(p, s));
  for (const Circle& c : world.circles) {
    best = std::min(best, std::hypot(p.x - c.center.x, p.y - c.center.y) - c.radius_m);
  }
  return best;
}

TEST(ScenarioTest, EveryShippedScenarioLoadsAndItsRouteClearsTheWalls) {
  const std::vector<std::string> names = ListScenarios();
  ASSERT_GE(names.size(), 8U) << "scenario directory: " << ScenarioDirectory();
  int eval = 0, train = 0;
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    eval += name.starts_with("eval-");
    train += name.starts_with("train-");
    EXPECT_TRUE(name.starts_with("eval-") || name.starts_with("train-"));
    auto scenario = LoadScenario(name);
    ASSERT_TRUE(scenario.ok()) << scenario.error().message;
    EXPECT_EQ(scenario->name, name);
    EXPECT_FALSE(scenario->description.empty());
    auto route = Route::Plan(scenario->route);
    ASSERT_TRUE(route.ok());
    // A 0.5 m wide robot: its centre stays 0.3 m away from every wall and obstacle.
    double worst = 1e9;
    for (double t = 0.0; t <= route->duration_s(); t += 0.1) {
      const Pose2D pose = route->StateAt(t).pose;
      worst = std::min(worst, Clearance(scenario->world, {pose.x_m, pose.y_m}));
    }
    EXPECT_GE(worst, 0.3);
    EXPECT_NEAR(scenario->route.limits.speed_mps, 0.3, 1e-12);
  }
  EXPECT_GE(eval, 5);
  EXPECT_GE(train, 3);
}

TEST(ScenarioTest, ParsesEverySectionAndResolvesTheWorldBesideTheFile) {
  const std::string text = R"(
name = "unit"
description = "test"
world = "../worlds/office.world"
seed = 9
time_origin_s = 1000.5
[route]
waypoints = [[1.2, 6], [2.5, 6.0]]
start_yaw_deg = 90
speed_mps = 0.25
[lidar]
rotation_hz = 10
points_per_second = 18000
clockwise = false
mount_x_m = 0.1
mount_yaw_deg = 180
[odometry]
track_width_m = 0.6
initial_left_mm = -2147483000
[labels]
eigen_ratio_threshold = 0.1
[[region]]
name = "a"
min = [0, 0]
max = [1, 1]
expect = "degenerate"
)";
  auto scenario = ParseScenario(text, ScenarioDirectory() + "/unit.toml");
  ASSERT_TRUE(scenario.ok()) << scenario.error().message;
  EXPECT_EQ(scenario->name, "unit");
  EXPECT_EQ(scenario->seed, 9U);
  EXPECT_DOUBLE_EQ(scenario->time_origin_s, 1000.5);
  EXPECT_FALSE(scenario->world.segments.empty());
  EXPECT_NEAR(*scenario->route.start_yaw_rad, M_PI / 2, 1e-12);
  EXPECT_DOUBLE_EQ(scenario->route.limits.speed_mps, 0.25);
  EXPECT_DOUBLE_EQ(scenario->lidar.rotation_hz, 10.0);
  EXPECT_FALSE(scenario->lidar.clockwise);
  EXPECT_NEAR(scenario->lidar.mount.yaw_rad, M_PI, 1e-12);
  EXPECT_DOUBLE_EQ(scenario->odometry.track_width_m, 0.6);
  EXPECT_EQ(scenario->odometry.initial_left_mm, -2147483000);
  EXPECT_DOUBLE_EQ(scenario->labels.eigen_ratio_threshold, 0.1);
  ASSERT_EQ(scenario->regions.size(), 1U);
  EXPECT_TRUE(scenario->regions[0].Contains(0.5, 0.5));
}

struct BadScenario {
  const char* text;
  const char* expected;
};

class ScenarioErrorTest : public ::testing::TestWithParam<BadScenario> {};

TEST_P(ScenarioErrorTest, NamesTheProblem) {
  auto scenario = ParseScenario(GetParam().text, ScenarioDirectory() + "/bad.toml");
  ASSERT_FALSE(scenario.ok());
  EXPECT_NE(scenario.error().message.find(GetParam().expected), std::string::npos)
      << scenario.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Malformed, ScenarioErrorTest,
    ::testing::Values(
        BadScenario{"world = \"../worlds/office.world\"\n[route]\nwaypoints = [[1.2,6],[2.5,6]]\n"
                    "speed = 0.3\n",
                    "bad.toml:4: [route] unknown key 'speed'"},
        BadScenario{"world = \"../worlds/office.world\"\n[route]\nwaypoints = [[1.2,6],[2.5,6]]\n"
                    "[lidar]\nrange_noise_m = -1\n",
                    "bad.toml:5: [lidar] range_noise_m must be in [0, 1], got -1"},
        BadScenario{"world = \"../worlds/office.world\"\n[route]\nwaypoints = [[1.2,6],[2.5]]\n",
                    "bad.toml:3: [route] waypoints: each point must be [x, y]"},
        BadScenario{"world = \"../worlds/nope.world\"\n[route]\nwaypoints = [[1,6],[2,6]]\n",
                    "cannot open world file"},
        BadScenario{"[route]\nwaypoints = [[1,6],[2,6]]\n", "missing key 'world'"},
        BadScenario{"world = \"../worlds/office.world\"\n", "missing table [route]"},
        BadScenario{"world = \"../worlds/office.world\"\n[route]\nwaypoints = [[1,6]]\n",
                    "waypoints needs at least two points"},
        BadScenario{"world = \"../worlds/office.world\"\n[route]\nwaypoints = [[1,6],[2,6]]\n"
                    "[lidar]\nrotation_hz = 6\n",
                    "points per packet"},
        BadScenario{"world = 3\n", "bad.toml:1: world must be a string"},
        BadScenario{"world = \"x\"\n[route\n", "bad.toml:2: "}));

TEST(ScenarioTest, UnknownNameListsTheKnownOnes) {
  auto scenario = LoadScenario("no-such-scenario");
  ASSERT_FALSE(scenario.ok());
  EXPECT_NE(scenario.error().message.find("eval-office"), std::string::npos);
}

}  // namespace
}  // namespace doa::sim
