#include "replay_fixture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include "common/atomic_file.h"
#include "common/pose2d.h"
#include "drivers/can_odom/agilex_frames.h"
#include "drivers/can_odom/candump_log.h"
#include "drivers/m10p/m10p_index.h"
#include "drivers/m10p/m10p_stream_writer.h"

namespace doa::daemon::testing {
namespace {

struct Segment {
  double x0, y0, x1, y1;
};

// Walls of the room plus three boxes, so that scan matching is constrained in x, y and yaw.
std::vector<Segment> World() {
  std::vector<Segment> walls = {{0, 0, 10, 0}, {10, 0, 10, 6}, {10, 6, 0, 6}, {0, 6, 0, 0}};
  const auto box = [&](double cx, double cy, double half) {
    walls.push_back({cx - half, cy - half, cx + half, cy - half});
    walls.push_back({cx + half, cy - half, cx + half, cy + half});
    walls.push_back({cx + half, cy + half, cx - half, cy + half});
    walls.push_back({cx - half, cy + half, cx - half, cy - half});
  };
  box(3.0, 1.2, 0.3);
  box(6.5, 4.6, 0.4);
  box(8.2, 1.8, 0.25);
  return walls;
}

// Distance along the ray to the nearest wall, +inf when none.
double CastRay(const std::vector<Segment>& walls, double x, double y, double angle) {
  const double dx = std::cos(angle);
  const double dy = std::sin(angle);
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : walls) {
    const double ex = s.x1 - s.x0;
    const double ey = s.y1 - s.y0;
    const double denominator = dx * ey - dy * ex;
    if (std::abs(denominator) < 1e-12) continue;
    const double t = ((s.x0 - x) * ey - (s.y0 - y) * ex) / denominator;
    const double u = ((s.x0 - x) * dy - (s.y0 - y) * dx) / denominator;
    if (t > 0 && u >= 0 && u <= 1 && t < best) best = t;
  }
  return best;
}

// Unicycle at constant v, w from the start pose; t in seconds since the start.
Pose2D TruePose(const TinyReplayOptions& o, double t) {
  const Pose2D start{1.5, 3.0, 0.0};
  const double w = o.angular_velocity_radps;
  const double v = o.linear_velocity_mps;
  if (std::abs(w) < 1e-12) return {start.x_m + v * t, start.y_m, start.yaw_rad};
  const double yaw = start.yaw_rad + w * t;
  return {start.x_m + v / w * (std::sin(yaw) - std::sin(start.yaw_rad)),
          start.y_m - v / w * (std::cos(yaw) - std::cos(start.yaw_rad)), yaw};
}

constexpr double kTrackWidthM = 0.5;

}  // namespace

Pose2D TinyReplayTruePose(const TinyReplayOptions& options, std::int64_t stamp_ns) {
  return TruePose(options, static_cast<double>(stamp_ns - kTinyReplayStartNs) * 1e-9);
}

Result<TinyReplay> WriteTinyReplay(const std::string& dir, const TinyReplayOptions& o) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) return Error{"cannot create " + dir + ": " + error.message()};
  const std::vector<Segment> walls = World();
  TinyReplay summary;

  m10p::StreamWriterOptions writer_options;
  writer_options.start_ns = kTinyReplayStartNs;
  writer_options.start_angle_offset_cdeg = 700;  // one packet per revolution straddles 0°
  m10p::M10pStreamWriter writer(writer_options);
  std::vector<std::uint8_t> bytes;
  std::vector<m10p::PacketRecord> index;
  std::vector<double> ranges;
  const auto end_ns = kTinyReplayStartNs + static_cast<std::int64_t>(o.duration_s * 1e9);
  const auto start_ns = kTinyReplayStartNs + static_cast<std::int64_t>(o.start_s * 1e9);
  while (writer.plan().stamp_ns < end_ns) {
    const m10p::PacketPlan& plan = writer.plan();
    ranges.assign(plan.point_count, 0.0);
    for (std::size_t k = 0; k < plan.point_count; ++k) {
      const Pose2D pose =
          TruePose(o, static_cast<double>(plan.sample_ns[k] - kTinyReplayStartNs) * 1e-9);
      const double range =
          CastRay(walls, pose.x_m, pose.y_m, pose.yaw_rad + plan.scan_angle_rad[k]);
      ranges[k] = range <= 25.0 ? range : std::numeric_limits<double>::quiet_NaN();
    }
    const std::size_t kept = bytes.size();
    m10p::PacketRecord record = writer.AppendPacket(ranges, bytes);
    if (record.stamp_ns < start_ns) {
      bytes.resize(kept);  // before this part of the drive: the packet is not in the folder
      continue;
    }
    record.offset_bytes = kept;  // the writer counts every byte it produced
    index.push_back(record);
  }
  summary.packets = index.size();
  summary.revolutions = index.size() / 24;
  if (index.empty()) return Error{"tiny replay: the options give no lidar packet"};
  summary.first_packet_stamp_ns = index[0].stamp_ns;
  if (Status s = WriteFileAtomically(
          dir + "/m10p.bin",
          std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
      !s) {
    return s.error();
  }
  if (Status s = m10p::WriteM10pIndexFile(dir + "/m10p.index", index); !s) return s.error();

  // 0x311 and 0x221 every 20 ms from 100 ms before the first point, exact wheel distances.
  std::vector<can_odom::CanFrame> frames;
  const double half_track = kTrackWidthM / 2.0;
  for (std::int64_t stamp = kTinyReplayStartNs - 100'000'000; stamp <= end_ns + 100'000'000;
       stamp += 20'000'000) {
    const double t = static_cast<double>(stamp - kTinyReplayStartNs) * 1e-9;
    if (t >= o.can_gap_start_s && t < o.can_gap_end_s) continue;
    if (t < o.start_s - 0.1) continue;
    const double travelled = t + 0.1;  // seconds of motion since the first frame
    const double left_m =
        (o.linear_velocity_mps - o.angular_velocity_radps * half_track) * travelled;
    const double right_m =
        (o.linear_velocity_mps + o.angular_velocity_radps * half_track) * travelled;
    can_odom::agilex::WheelOdometers odometers;
    odometers.left_mm = static_cast<std::int32_t>(std::lround(left_m * 1000.0));
    odometers.right_mm = static_cast<std::int32_t>(std::lround(right_m * 1000.0));
    if (o.odometer_reset_at_s > 0 && t >= o.odometer_reset_at_s) {
      // The base controller restarted: its counters start again from zero.
      const double at = o.odometer_reset_at_s + 0.1;
      odometers.left_mm -= static_cast<std::int32_t>(std::lround(
          (o.linear_velocity_mps - o.angular_velocity_radps * half_track) * at * 1000.0));
      odometers.right_mm -= static_cast<std::int32_t>(std::lround(
          (o.linear_velocity_mps + o.angular_velocity_radps * half_track) * at * 1000.0));
    }
    if (o.odometer_glitch_at_s > 0 && std::abs(t - o.odometer_glitch_at_s) < 0.0101) {
      odometers.left_mm += 100'000;  // one corrupt frame: 100 m in 20 ms
      odometers.right_mm -= 100'000;
    }
    frames.push_back(can_odom::agilex::EncodeWheelOdometers(odometers, stamp));
    can_odom::agilex::MotionState motion;
    motion.linear_velocity_mmps =
        static_cast<std::int16_t>(std::lround(o.linear_velocity_mps * 1000.0));
    motion.angular_velocity_mradps =
        static_cast<std::int16_t>(std::lround(o.angular_velocity_radps * 1000.0));
    frames.push_back(can_odom::agilex::EncodeMotionState(motion, stamp + 1'000'000));
  }
  if (o.can_burst_frames > 0) {
    // Other traffic at the bus's full rate (a 0x221 frame every 250 us: ~4000 frames/s, what
    // 500 kbit/s carries), between the robot's own frames.
    const auto burst_ns = kTinyReplayStartNs + static_cast<std::int64_t>(o.can_burst_at_s * 1e9);
    for (std::int64_t k = 0; k < o.can_burst_frames; ++k) {
      can_odom::agilex::MotionState motion;
      motion.linear_velocity_mmps = static_cast<std::int16_t>(k % 1000);
      frames.push_back(can_odom::agilex::EncodeMotionState(motion, burst_ns + k * 250'000 + 3));
    }
    std::stable_sort(frames.begin(), frames.end(),
                     [](const can_odom::CanFrame& a, const can_odom::CanFrame& b) {
                       return a.stamp_ns < b.stamp_ns;
                     });
  }
  summary.can_frames = frames.size();
  if (frames.empty()) return Error{"tiny replay: the options give no CAN frame"};
  summary.first_can_stamp_ns = frames[0].stamp_ns;
  if (Status s = can_odom::WriteCandumpFile(dir + "/odom.candump", frames); !s) return s.error();

  const std::string meta =
      "# tiny replay written by tests/daemon/replay_fixture.cc\n"
      "scenario=daemon-test-room\nm10p_clockwise=true\nm10p_angle_offset_deg=0\n"
      "m10p_min_range_m=0.15\nm10p_max_range_m=25\nlidar_mount_x_m=0\nlidar_mount_y_m=0\n"
      "lidar_mount_yaw_rad=0\nodometry_track_width_m=0.5\n";
  if (Status s = WriteFileAtomically(dir + "/meta.txt", meta); !s) return s.error();
  return summary;
}

}  // namespace doa::daemon::testing
