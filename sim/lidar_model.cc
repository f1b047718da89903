#include "sim/lidar_model.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "drivers/m10p/m10p_packet.h"

namespace doa::sim {
namespace {

constexpr double kPacketSpan_deg = 15.0;
constexpr int kPacketOverheadBytes = 20;  // header, length, angle, speed, time stamp, tail

}  // namespace

Status ValidateLidarConfig(const LidarConfig& config) {
  auto fail = [](const std::string& what) { return Status(Error{what}); };
  if (!(config.rotation_hz > 0.0) || !(config.points_per_second > 0.0)) {
    return fail("rotation_hz and points_per_second must be > 0");
  }
  const double points_per_packet =
      config.points_per_second / (LidarSimulator::kPacketsPerRevolution * config.rotation_hz);
  if (points_per_packet > static_cast<double>(m10p::kMaxPointsPerPacket)) {
    return fail("points_per_second / (24 · rotation_hz) = " + std::to_string(points_per_packet) +
                " points per packet, above the " + std::to_string(m10p::kMaxPointsPerPacket) +
                " that fit in one packet");
  }
  if (points_per_packet < 1.0) return fail("fewer than one point per packet");
  // 10 bits a byte, 20 + 2n bytes a packet, 24 packets a revolution.
  const double bits_per_s = (20.0 + 2.0 * points_per_packet) *
                            LidarSimulator::kPacketsPerRevolution * config.rotation_hz * 10.0;
  if (bits_per_s > config.baud) {
    return fail("the packet stream needs " + std::to_string(bits_per_s) + " bit/s, above baud " +
                std::to_string(config.baud));
  }
  if (!(config.min_range_m >= 0.0) || !(config.min_range_m < config.max_range_m)) {
    return fail("min_range_m must be >= 0 and below max_range_m");
  }
  if (!(config.detect_range_m > 0.0)) return fail("detect_range_m must be > 0");
  if (config.range_noise_m < 0.0 || config.range_noise_per_m < 0.0 ||
      config.dropout_probability < 0.0 || config.dropout_probability > 1.0 ||
      config.latency_s < 0.0 || config.latency_jitter_s < 0.0 || config.start_delay_s < 0.0) {
    return fail("noise, dropout, latency and start delay must be >= 0 (dropout <= 1)");
  }
  return Status::Ok();
}

std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  // SplitMix64 finaliser over seed and stream id: distinct streams are uncorrelated.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

LidarSimulator::LidarSimulator(const LidarConfig& config, const RayCaster& caster,
                               const Route& route, std::uint64_t seed)
    : config_(config),
      caster_(caster),
      route_(route),
      geometry_(config.Geometry()),
      noise_prng_(DeriveSeed(seed, 1)),
      timing_prng_(DeriveSeed(seed, 2)) {}

double LidarSimulator::PacketWindowStartS(std::uint64_t index) const {
  return config_.start_delay_s +
         static_cast<double>(index) / (kPacketsPerRevolution * config_.rotation_hz);
}

double LidarSimulator::RevolutionStartS(std::uint64_t revolution) const {
  // Revolution r starts where the packet angle crosses 0°, i.e. (360 − phase)° into the spin
  // for r ≥ 1 (revolution 0 starts with the first packet).
  if (revolution == 0) return config_.start_delay_s;
  const double phase = std::fmod(config_.packet_phase_deg, 360.0);
  return config_.start_delay_s +
         (static_cast<double>(revolution) * 360.0 - phase) / (360.0 * config_.rotation_hz);
}

std::uint16_t LidarSimulator::Measure(const Pose2D& sensor_pose, double scan_angle_rad,
                                      PointTruth& truth) {
  // Draw the same random numbers for every point, hit or not, so one change in the world
  // does not reshuffle the noise of every later point.
  const double dropout_draw = unit_uniform_(noise_prng_);
  const double noise_draw = unit_normal_(noise_prng_);
  truth.valid_return = false;
  const double yaw = sensor_pose.yaw_rad + scan_angle_rad;
  const Vec2 dir{std::cos(yaw), std::sin(yaw)};
  const double cast_range = std::max(config_.detect_range_m, config_.max_range_m) + 1.0;
  const RayHit hit = caster_.Cast({sensor_pose.x_m, sensor_pose.y_m}, dir, cast_range);
  if (!hit.hit) return kNoReturn;
  const double cos_incidence = std::max(0.0, -Dot(hit.normal, dir));
  if (hit.range_m > config_.detect_range_m * std::sqrt(cos_incidence)) return kNoReturn;
  if (dropout_draw < config_.dropout_probability) return 0;
  const double sigma_m = config_.range_noise_m + config_.range_noise_per_m * hit.range_m;
  const double measured_m = hit.range_m + sigma_m * noise_draw;
  const double mm = std::clamp(std::round(measured_m * 1000.0), 0.0, 65534.0);
  const auto distance_mm = static_cast<std::uint16_t>(mm);
  const double reported_m = distance_mm * 1e-3;
  truth.valid_return = reported_m >= config_.min_range_m && reported_m <= config_.max_range_m;
  truth.normal_world = hit.normal;
  return distance_mm;
}

void LidarSimulator::NextPacket(SimPacket& packet, std::vector<PointTruth>& truth) {
  const std::uint64_t k = next_index_++;
  const double points_per_packet =
      config_.points_per_second / (kPacketsPerRevolution * config_.rotation_hz);
  const auto count = static_cast<int>(std::floor(static_cast<double>(k + 1) * points_per_packet) -
                                      std::floor(static_cast<double>(k) * points_per_packet));
  const double start_abs_deg = config_.packet_phase_deg + kPacketSpan_deg * static_cast<double>(k);
  const auto base_revolution = static_cast<std::uint64_t>(std::floor(start_abs_deg / 360.0));
  const auto start_cdeg =
      static_cast<int>(std::lround(std::fmod(start_abs_deg, 360.0) * 100.0)) % 36000;

  packet.index = k;
  packet.revolution = base_revolution;
  packet.start_angle_cdeg = static_cast<std::uint16_t>(start_cdeg);
  packet.motor_speed = config_.motor_speed;
  packet.point_count = static_cast<std::uint16_t>(count);
  truth.assign(static_cast<std::size_t>(count), PointTruth{});

  const double window_start_s = PacketWindowStartS(k);
  const double seconds_per_deg = 1.0 / (360.0 * config_.rotation_hz);
  double last_point_s = window_start_s;
  for (int i = 0; i < count; ++i) {
    // The decoder's angle of point i (count-all-slots: A + 15°·i/m), so the ray cast here is
    // exactly the beam the driver will report.
    const double packet_cdeg = m10p::PointPacketAngleCdeg(
        packet.start_angle_cdeg, static_cast<std::size_t>(i), static_cast<std::size_t>(count));
    const double offset_deg = kPacketSpan_deg * i / count;
    PointTruth& point = truth[static_cast<std::size_t>(i)];
    point.revolution =
        start_cdeg / 100.0 + offset_deg >= 360.0 ? base_revolution + 1 : base_revolution;
    const double t_s = window_start_s + offset_deg * seconds_per_deg;
    last_point_s = t_s;
    const Pose2D sensor_pose = Compose(route_.StateAt(t_s).pose, config_.mount);
    packet.distances_mm[i] =
        Measure(sensor_pose, m10p::PacketAngleToScanAngleRad(geometry_, packet_cdeg), point);
  }

  const double tx_s = (kPacketOverheadBytes + 2 * count) * 10.0 / config_.baud;
  const double jitter_s = config_.latency_jitter_s * unit_normal_(timing_prng_);
  const double arrival_s = last_point_s + tx_s + std::max(0.0, config_.latency_s + jitter_s);
  // A packet cannot finish arriving before the previous one plus its own transmission.
  packet.stamp_s = k == 0 ? arrival_s : std::max(arrival_s, last_stamp_s_ + tx_s);
  last_stamp_s_ = packet.stamp_s;
}

}  // namespace doa::sim
