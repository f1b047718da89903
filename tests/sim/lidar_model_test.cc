#include "sim/lidar_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "drivers/m10p/m10p_geometry.h"

namespace doa::sim {
namespace {

// A robot standing still at (4, 2) facing 30° in a 10 m × 6 m room.
class StillRobotInRoom : public ::testing::Test {
 protected:
  StillRobotInRoom() : world_(MakeWorld()), caster_(world_), route_(MakeRoute()) {}

  static World MakeWorld() {
    auto world = ParseWorld("polygon 0 0 10 0 10 6 0 6\n", "room");
    EXPECT_TRUE(world.ok());
    return *world;
  }
  static Route MakeRoute() {
    RouteSpec spec;
    spec.waypoints = {{4, 2}, {4.5, 2}};
    spec.start_yaw_rad = std::numbers::pi / 6;
    spec.start_dwell_s = 60.0;
    auto route = Route::Plan(spec);
    EXPECT_TRUE(route.ok());
    return *route;
  }
  // Distance from (4, 2) along world direction yaw to the room's walls.
  static double TrueRange(double yaw) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    double t = 1e9;
    if (c > 1e-12) t = std::min(t, (10.0 - 4.0) / c);
    if (c < -1e-12) t = std::min(t, (0.0 - 4.0) / c);
    if (s > 1e-12) t = std::min(t, (6.0 - 2.0) / s);
    if (s < -1e-12) t = std::min(t, (0.0 - 2.0) / s);
    return t;
  }

  World world_;
  RayCaster caster_;
  Route route_;
};

TEST_F(StillRobotInRoom, NoiseFreeDistancesAreTheExactRangesRoundedToMm) {
  LidarConfig config;
  config.range_noise_m = 0.0;
  config.range_noise_per_m = 0.0;
  config.dropout_probability = 0.0;
  LidarSimulator lidar(config, caster_, route_, 7);
  const m10p::M10pGeometry geometry = config.Geometry();
  SimPacket packet;
  std::vector<PointTruth> truth;
  int points = 0;
  for (int k = 0; k < 24; ++k) {
    lidar.NextPacket(packet, truth);
    ASSERT_EQ(packet.start_angle_cdeg, k * 1500);
    ASSERT_TRUE(packet.point_count == 69 || packet.point_count == 70) << packet.point_count;
    for (std::size_t i = 0; i < packet.point_count; ++i) {
      const double cdeg =
          m10p::PointPacketAngleCdeg(packet.start_angle_cdeg, i, packet.point_count);
      const double yaw = std::numbers::pi / 6 + m10p::PacketAngleToScanAngleRad(geometry, cdeg);
      const double expected_mm = std::round(TrueRange(yaw) * 1000.0);
      ASSERT_EQ(packet.distances_mm[i], expected_mm) << "packet " << k << " point " << i;
      ASSERT_TRUE(truth[i].valid_return);
      ASSERT_EQ(truth[i].revolution, 0U);
      ++points;
    }
  }
  // 20 000 points/s at 12 Hz.
  EXPECT_TRUE(points == 1666 || points == 1667) << points;
}

TEST_F(StillRobotInRoom, PacketTimingFollowsTheSerialLink) {
  LidarConfig config;
  config.latency_jitter_s = 0.0;
  LidarSimulator lidar(config, caster_, route_, 7);
  SimPacket packet;
  std::vector<PointTruth> truth;
  double previous = 0.0;
  for (int k = 0; k < 48; ++k) {
    lidar.NextPacket(packet, truth);
    const double tx_s = (20.0 + 2.0 * packet.point_count) * 10.0 / 500000.0;
    const double last_point_s =
        lidar.PacketWindowStartS(packet.index) +
        (15.0 * (packet.point_count - 1) / packet.point_count) / (360.0 * 12.0);
    EXPECT_NEAR(packet.stamp_s, last_point_s + tx_s + config.latency_s, 1e-12);
    EXPECT_GT(packet.stamp_s, previous);
    previous = packet.stamp_s;
  }
  EXPECT_EQ(packet.revolution, 1U);
}

TEST_F(StillRobotInRoom, DetectionRangeShrinksWithIncidence) {
  LidarConfig config;
  config.detect_range_m = 5.0;  // 4 m to the north wall at 0°, 6 m to the east wall
  config.range_noise_m = 0.0;
  config.range_noise_per_m = 0.0;
  config.dropout_probability = 0.0;
  LidarSimulator lidar(config, caster_, route_, 7);
  const m10p::M10pGeometry geometry = config.Geometry();
  SimPacket packet;
  std::vector<PointTruth> truth;
  int returns = 0, no_returns = 0;
  for (int k = 0; k < 24; ++k) {
    lidar.NextPacket(packet, truth);
    for (std::size_t i = 0; i < packet.point_count; ++i) {
      const double cdeg =
          m10p::PointPacketAngleCdeg(packet.start_angle_cdeg, i, packet.point_count);
      const double yaw = std::numbers::pi / 6 + m10p::PacketAngleToScanAngleRad(geometry, cdeg);
      const double range = TrueRange(yaw);
      // Which wall: the incidence cosine is the direction's component along that wall's normal.
      const double c = std::cos(yaw), s = std::sin(yaw);
      const double x_hit = 4.0 + range * c;
      const double cos_inc =
          (std::abs(x_hit - 10.0) < 1e-9 || std::abs(x_hit) < 1e-9) ? std::abs(c) : std::abs(s);
      const bool visible = range <= 5.0 * std::sqrt(cos_inc);
      if (std::abs(range - 5.0 * std::sqrt(cos_inc)) < 1e-6) continue;  // on the edge
      if (visible) {
        ++returns;
        ASSERT_NE(packet.distances_mm[i], LidarSimulator::kNoReturn);
      } else {
        ++no_returns;
        ASSERT_EQ(packet.distances_mm[i], LidarSimulator::kNoReturn);
        ASSERT_FALSE(truth[i].valid_return);
      }
    }
  }
  EXPECT_GT(returns, 100);
  EXPECT_GT(no_returns, 100);
}

TEST_F(StillRobotInRoom, NoiseHasTheConfiguredSpreadAndIsSeeded) {
  LidarConfig config;
  config.range_noise_m = 0.02;
  config.range_noise_per_m = 0.0;
  config.dropout_probability = 0.1;
  LidarSimulator a(config, caster_, route_, 11), b(config, caster_, route_, 11),
      c(config, caster_, route_, 12);
  const m10p::M10pGeometry geometry = config.Geometry();
  SimPacket pa, pb, pc;
  std::vector<PointTruth> ta, tb, tc;
  double sum_sq = 0.0;
  int n = 0, dropouts = 0, differing = 0;
  for (int k = 0; k < 24 * 5; ++k) {
    a.NextPacket(pa, ta);
    b.NextPacket(pb, tb);
    c.NextPacket(pc, tc);
    for (std::size_t i = 0; i < pa.point_count; ++i) {
      ASSERT_EQ(pa.distances_mm[i], pb.distances_mm[i]);  // same seed, same bytes
      differing += pa.distances_mm[i] != pc.distances_mm[i];
      if (pa.distances_mm[i] == 0) {
        ++dropouts;
        continue;
      }
      const double cdeg = m10p::PointPacketAngleCdeg(pa.start_angle_cdeg, i, pa.point_count);
      const double yaw = std::numbers::pi / 6 + m10p::PacketAngleToScanAngleRad(geometry, cdeg);
      const double err = pa.distances_mm[i] * 1e-3 - TrueRange(yaw);
      sum_sq += err * err;
      ++n;
    }
  }
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.02, 0.002);
  EXPECT_NEAR(dropouts / static_cast<double>(n + dropouts), 0.1, 0.02);
  EXPECT_GT(differing, n / 2);
}

}  // namespace
}  // namespace doa::sim
