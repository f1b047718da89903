#include "sim/simulator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <vector>

#include "drivers/can_odom/agilex_frames.h"
#include "drivers/can_odom/agilex_protocol.h"
#include "drivers/can_odom/wheel_odometry.h"
#include "drivers/m10p/m10p_decoder.h"
#include "drivers/m10p/m10p_packet.h"
#include "sim/lidar_model.h"
#include "sim/odometry_model.h"
#include "sim/ray_caster.h"
#include "sim/scan_odometry_join.h"

namespace doa::sim {
namespace {

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
// Traffic continues this long after the route ends so the last revolution is decoded and has
// odometry after its stamp.
constexpr double kTail_s = 0.3;

std::int64_t ToNs(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }
// CAN stamps in whole microseconds: what a candump log can hold, so a replay decodes the same.
std::int64_t ToUsResolutionNs(double t_s) {
  return static_cast<std::int64_t>(std::llround(t_s * 1e6)) * 1000;
}

std::int16_t ToInt16(double value) {
  return static_cast<std::int16_t>(std::clamp(std::lround(value), -32768L, 32767L));
}

}  // namespace

struct Simulator::Impl {
  Impl(const Scenario& s, std::uint64_t seed_value, Route planned)
      : scenario(s),
        seed(seed_value),
        route(std::move(planned)),
        caster(scenario.world),
        lidar(scenario.lidar, caster, route, seed),
        odometry(scenario.odometry, route, seed),
        decoder(DecoderOptions(scenario.lidar)),
        integrator(IntegratorOptions(scenario.odometry)) {
    origin_ns = static_cast<std::int64_t>(std::llround(scenario.time_origin_s * 1e6)) * 1000;
    stop_s = route.duration_s() + kTail_s;
    PrepareNextPacket();
  }

  static m10p::ScanAssemblerOptions DecoderOptions(const LidarConfig& lidar) {
    m10p::ScanAssemblerOptions options;
    options.geometry = lidar.Geometry();
    return options;
  }
  static can_odom::WheelOdometryOptions IntegratorOptions(const OdometryConfig& odom) {
    can_odom::WheelOdometryOptions options;
    options.effective_track_width_m = odom.track_width_m;
    return options;
  }

  void PrepareNextPacket() {
    lidar.NextPacket(packet, truth);
    packet_size = m10p::EncodeDataPacket(
        packet.start_angle_cdeg, packet.motor_speed,
        std::span<const std::uint16_t>(packet.distances_mm, packet.point_count),
        m10p::PacketTimestamp{}, packet_bytes);
    packet_stamp_ns = packet.stamp_s <= stop_s ? origin_ns + ToNs(packet.stamp_s) : kNever;
  }

  void RefillCan() {
    OdometryReport report;
    odometry.NextReport(report);
    if (report.sample_s > stop_s) {
      can_done = true;
      return;
    }
    can_odom::agilex::MotionState motion;
    motion.linear_velocity_mmps = ToInt16(report.linear_velocity_mps * 1000.0);
    motion.angular_velocity_mradps = ToInt16(report.angular_velocity_radps * 1000.0);
    can_queue.push_back(can_odom::agilex::EncodeMotionState(
        motion, origin_ns + ToUsResolutionNs(report.velocity_stamp_s)));
    can_queue.push_back(can_odom::agilex::EncodeWheelOdometers(
        {report.left_odometer_mm, report.right_odometer_mm},
        origin_ns + ToUsResolutionNs(report.odometer_stamp_s)));
    if (report.has_state) {
      can_odom::agilex::SystemState state;
      state.vehicle_state = 0x00;  // normal
      state.control_mode = 0x01;   // CAN command mode
      state.battery_voltage_dv =
          static_cast<std::uint16_t>(std::lround(report.battery_voltage_v * 10.0));
      state.rolling_counter = report.state_counter;
      can_queue.push_back(can_odom::agilex::EncodeSystemState(
          state, origin_ns + ToUsResolutionNs(report.state_stamp_s)));
    }
  }

  std::int64_t NextCanStamp() {
    if (can_queue.empty() && !can_done) RefillCan();
    return can_queue.empty() ? kNever : can_queue.front().stamp_ns;
  }

  std::int64_t NextGroundTruthStamp() const {
    const double t_s = static_cast<double>(gt_index) / kGroundTruthRateHz;
    return t_s <= stop_s ? origin_ns + ToNs(t_s) : kNever;
  }

  void ProcessCan() {
    const can_odom::CanFrame frame = can_queue.front();
    can_queue.pop_front();
    ++stats.can_frames;
    if (sink != nullptr) sink->OnCanFrame(frame);
    if (integrator.AddEvent(protocol.Decode(frame))) {
      if (sink != nullptr) sink->OnOdometry(integrator.latest());
      joiner.AddOdometry(integrator.latest());
    }
  }

  void ProcessGroundTruth() {
    const std::int64_t stamp = NextGroundTruthStamp();
    ++gt_index;
    ++stats.ground_truth_samples;
    if (sink != nullptr) sink->OnGroundTruth(stamp, TruePoseAt(stamp));
  }

  void ProcessPacket() {
    // Labels: points arrive in revolution order, so every revolution before this packet's
    // first point is complete.
    for (const PointTruth& point : truth) {
      if (point.valid_return) information[point.revolution].Add(point.normal_world);
    }
    const std::uint64_t first_revolution = truth.empty() ? 0 : truth.front().revolution;
    for (auto it = information.begin(); it != information.end() && it->first < first_revolution;) {
      labels[it->first] = it->second.Label(scenario.labels);
      it = information.erase(it);
    }
    ++stats.lidar_packets;
    stats.lidar_bytes += packet_size;
    const std::span<const std::uint8_t> bytes(packet_bytes.data(), packet_size);
    if (sink != nullptr) sink->OnLidarPacket(bytes, packet_stamp_ns);
    decoder.Feed(bytes, packet_stamp_ns, joiner);
    PrepareNextPacket();
  }

  // Processes the earliest pending event; false when every stream has ended. CAN goes first on
  // equal stamps, then ground truth, then the lidar (the replay reader uses the same order).
  bool Step() {
    const std::int64_t can_ns = NextCanStamp();
    const std::int64_t gt_ns = NextGroundTruthStamp();
    if (can_ns == kNever && gt_ns == kNever && packet_stamp_ns == kNever) return false;
    if (can_ns <= gt_ns && can_ns <= packet_stamp_ns) {
      ProcessCan();
    } else if (gt_ns <= packet_stamp_ns) {
      ProcessGroundTruth();
    } else {
      ProcessPacket();
    }
    return true;
  }

  std::uint64_t RevolutionOf(const LaserScan& scan) const {
    const double mid_s = 0.5 * static_cast<double>(scan.first_stamp_ns - origin_ns) * 1e-9 +
                         0.5 * static_cast<double>(scan.last_stamp_ns - origin_ns) * 1e-9;
    const LidarConfig& l = scenario.lidar;
    const double turns =
        ((mid_s - l.start_delay_s) * 360.0 * l.rotation_hz + l.packet_phase_deg) / 360.0;
    return turns <= 0.0 ? 0 : static_cast<std::uint64_t>(std::floor(turns));
  }

  Pose2D TruePoseAt(std::int64_t stamp_ns) const {
    return route.StateAt(static_cast<double>(stamp_ns - origin_ns) * 1e-9).pose;
  }

  bool Next(SimFrame& frame) {
    JoinedScan joined;
    for (;;) {
      if (joiner.PopReady(joined)) break;
      if (finished) return false;
      if (!Step()) {
        finished = true;
        joiner.Finish();
        stats.dropped_scans =
            joiner.stats().dropped_at_end + joiner.stats().dropped_before_odometry;
      }
    }
    frame.index = stats.scans++;
    frame.scan = joined.scan;
    frame.stamp_ns = joined.scan.first_stamp_ns;
    frame.odometry_pose = joined.odometry_pose;
    frame.true_pose = TruePoseAt(frame.stamp_ns);
    const std::uint64_t revolution = RevolutionOf(joined.scan);
    const auto label = labels.find(revolution);
    if (label != labels.end()) {
      frame.degenerate = label->second.degenerate;
      frame.eigen_ratio = label->second.eigen_ratio;
      frame.label_returns = label->second.returns;
    } else {
      frame.degenerate = false;
      frame.eigen_ratio = 0.0;
      frame.label_returns = 0;
    }
    labels.erase(labels.begin(), labels.upper_bound(revolution));
    return true;
  }

  Scenario scenario;
  std::uint64_t seed;
  Route route;
  RayCaster caster;
  LidarSimulator lidar;
  OdometrySimulator odometry;
  m10p::M10pDecoder decoder;
  can_odom::AgilexV2Protocol protocol;
  can_odom::WheelOdometryIntegrator integrator;
  ScanOdometryJoiner joiner;
  TrafficSink* sink = nullptr;
  std::int64_t origin_ns = 0;
  double stop_s = 0.0;

  SimPacket packet;
  std::vector<PointTruth> truth;
  std::array<std::uint8_t, m10p::kMaxDataPacketBytes> packet_bytes{};
  std::size_t packet_size = 0;
  std::int64_t packet_stamp_ns = kNever;
  std::deque<can_odom::CanFrame> can_queue;
  bool can_done = false;
  std::uint64_t gt_index = 0;
  std::map<std::uint64_t, InformationAccumulator> information;
  std::map<std::uint64_t, RevolutionLabel> labels;
  bool finished = false;
  SimStats stats;
};

Result<std::unique_ptr<Simulator>> Simulator::Create(const Scenario& scenario,
                                                     std::optional<std::uint64_t> seed) {
  auto route = Route::Plan(scenario.route);
  if (!route) return Error{scenario.name + ": " + route.error().message};
  if (Status s = ValidateLidarConfig(scenario.lidar); !s) {
    return Error{scenario.name + ": lidar: " + s.error().message};
  }
  if (!(scenario.odometry.rate_hz > 0.0) || !(scenario.odometry.state_rate_hz > 0.0) ||
      !(scenario.odometry.track_width_m > 0.0)) {
    return Error{scenario.name +
                 ": odometry: rate_hz, state_rate_hz and track_width_m must be > 0"};
  }
  if (scenario.world.segments.empty() && scenario.world.circles.empty()) {
    return Error{scenario.name + ": the world is empty"};
  }
  auto impl = std::make_unique<Impl>(scenario, seed.value_or(scenario.seed), std::move(*route));
  return std::unique_ptr<Simulator>(new Simulator(std::move(impl)));
}

Simulator::Simulator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulator::~Simulator() = default;

bool Simulator::Next(SimFrame& frame) { return impl_->Next(frame); }
void Simulator::SetTrafficSink(TrafficSink* sink) { impl_->sink = sink; }
Pose2D Simulator::TruePoseAt(std::int64_t stamp_ns) const { return impl_->TruePoseAt(stamp_ns); }
std::int64_t Simulator::time_origin_ns() const { return impl_->origin_ns; }
double Simulator::duration_s() const { return impl_->stop_s; }
std::uint64_t Simulator::seed() const { return impl_->seed; }
const Scenario& Simulator::scenario() const { return impl_->scenario; }
const SimStats& Simulator::stats() const { return impl_->stats; }
double Simulator::odometry_track_width_m() const { return impl_->scenario.odometry.track_width_m; }

}  // namespace doa::sim
