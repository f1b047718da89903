// The simulated LSlidar M10P: a spinning range finder (12 Hz, 20 000 points/s, 24 packets of
// 15° per revolution, /work/shared/protocols/m10p-serial.md) ray cast against the world while
// the robot moves, with range noise, dropouts, an incidence-dependent detection range and the
// serial timing of each packet (what m10p.index records).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "common/pose2d.h"
#include "common/result.h"
#include "drivers/m10p/m10p_geometry.h"
#include "sim/ray_caster.h"
#include "sim/route.h"

namespace doa::sim {

struct LidarConfig {
  double rotation_hz = 12.0;
  double points_per_second = 20000.0;
  // Range noise σ(r) = range_noise_m + range_noise_per_m · r (Gaussian, then rounded to mm).
  double range_noise_m = 0.01;
  double range_noise_per_m = 0.0005;
  // Detection: a surface at range r and incidence angle φ (to its normal) returns when
  // r ≤ detect_range_m · sqrt(cos φ): received power ∝ cos φ / r² for a diffuse wall, scaled so a
  // wall facing the sensor is seen up to detect_range_m. Along a corridor wall 1 m away this
  // limits the visible wall to ≈ 8.5 m ahead and behind: the corridor's real information horizon.
  double detect_range_m = 25.0;
  // Independent per-point dropouts, reported as distance 0 (below the valid window).
  double dropout_probability = 0.005;
  // Valid window the driver applies (vendor launch file: 0.15–25 m).
  double min_range_m = 0.15;
  double max_range_m = 25.0;
  // Angle of the first packet of a revolution, degrees (0 = packets aligned with 0°; other
  // values make one packet per revolution straddle 0° as on a real unit).
  double packet_phase_deg = 0.0;
  // Packet angle (0.01° in the packet) → scan angle (CCW, sensor frame): see M10pGeometry.
  bool clockwise = true;
  double angle_offset_deg = 0.0;
  std::uint16_t motor_speed = 3475;  // the undocumented field, a typical value
  // Serial link: a packet is sent as soon as its last point is sampled, so its last byte
  // arrives tx time (10 bits a byte at `baud`) + latency after that point (the drivers' timing
  // model, drivers/m10p/m10p_geometry.h, assumes latency 0); latency_jitter_s is Gaussian σ,
  // and stamps never go backwards.
  double baud = 500000.0;
  double latency_s = 0.0005;
  double latency_jitter_s = 0.0001;
  // The head starts spinning this long after odometry and ground truth start, so the first
  // scan already has odometry before it.
  double start_delay_s = 0.1;
  Pose2D mount;  // sensor pose in the base frame

  // What the receiving driver must be configured with to decode this lidar's bytes.
  m10p::M10pGeometry Geometry() const {
    m10p::M10pGeometry g;
    g.clockwise = clockwise;
    g.angle_offset_deg = angle_offset_deg;
    g.min_range_m = static_cast<float>(min_range_m);
    g.max_range_m = static_cast<float>(max_range_m);
    return g;
  }
};

// One data packet before byte encoding, plus the truth the simulator keeps about it.
struct SimPacket {
  std::uint64_t index = 0;       // packet counter since start (24 per revolution)
  std::uint64_t revolution = 0;  // revolution of its first point
  std::uint16_t start_angle_cdeg = 0;
  std::uint16_t motor_speed = 0;
  std::uint16_t point_count = 0;
  std::uint16_t distances_mm[90] = {};  // point_count used; 0xFFFF = no return
  double stamp_s = 0.0;                 // arrival time of the packet's last byte, simulator time
};

// Per-point truth used for the degeneracy label: the hit surface normal in the world frame and
// the revolution the point belongs to (the revolution split at the 0° packet-angle wrap).
struct PointTruth {
  std::uint64_t revolution = 0;
  bool valid_return = false;  // inside the valid window, not dropped
  Vec2 normal_world;
};

class LidarSimulator {
 public:
  static constexpr std::uint16_t kNoReturn = 0xFFFF;
  static constexpr int kPacketsPerRevolution = 24;

  LidarSimulator(const LidarConfig& config, const RayCaster& caster, const Route& route,
                 std::uint64_t seed);

  // Generates the next packet; `truth` receives one entry per point (cleared first).
  void NextPacket(SimPacket& packet, std::vector<PointTruth>& truth);

  // Start of a packet's angular window (before it is sent), simulator time.
  double PacketWindowStartS(std::uint64_t index) const;
  double RevolutionStartS(std::uint64_t revolution) const;
  const LidarConfig& config() const { return config_; }

 private:
  std::uint16_t Measure(const Pose2D& sensor_pose, double scan_angle_rad, PointTruth& truth);

  LidarConfig config_;
  const RayCaster& caster_;
  const Route& route_;
  m10p::M10pGeometry geometry_;
  std::mt19937_64 noise_prng_;
  std::mt19937_64 timing_prng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  std::uniform_real_distribution<double> unit_uniform_{0.0, 1.0};
  std::uint64_t next_index_ = 0;
  double last_stamp_s_ = 0.0;
};

// Checks what the model needs to stay inside the protocol (≤ 80 points per packet, a link fast
// enough for the stream, a valid window); the error names the field.
Status ValidateLidarConfig(const LidarConfig& config);

// Deterministic, well-mixed seeds for independent random streams from one scenario seed.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream);

}  // namespace doa::sim
