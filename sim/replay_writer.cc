#include "sim/replay_writer.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <vector>

#include "common/tum_trajectory.h"
#include "drivers/can_odom/candump_log.h"
#include "drivers/m10p/m10p_index.h"
#include "sim/labels_csv.h"
#include "sim/route.h"

namespace doa::sim {
namespace {

constexpr double kPi = std::numbers::pi;

std::string SecondsText(std::int64_t stamp_ns) {
  char text[48];
  std::snprintf(text, sizeof text, "%lld.%09lld", static_cast<long long>(stamp_ns / 1'000'000'000),
                static_cast<long long>(stamp_ns % 1'000'000'000));
  return text;
}

// CARMEN stamps: seconds with microseconds, as its logs write them.
std::string CarmenStamp(std::int64_t stamp_ns) {
  char text[48];
  std::snprintf(text, sizeof text, "%lld.%06lld", static_cast<long long>(stamp_ns / 1'000'000'000),
                static_cast<long long>((stamp_ns % 1'000'000'000) / 1000));
  return text;
}

// Streams the traffic into the folder's files as the simulator produces it.
class FolderSink final : public TrafficSink {
 public:
  FolderSink(const std::string& dir, const Pose2D& mount) : dir_(dir), mount_(mount) {
    bin_.open(Temp("m10p.bin"), std::ios::binary | std::ios::trunc);
    candump_.open(Temp("odom.candump"), std::ios::trunc);
    gt_.open(Temp("gt.tum"), std::ios::trunc);
    labels_.open(Temp("labels.csv"), std::ios::trunc);
    clf_.open(Temp("log.clf"), std::ios::trunc);
    gt_ << "# ground truth, base frame, world coordinates: timestamp tx ty tz qx qy qz qw\n";
    labels_ << "stamp_s,degenerate,eigen_ratio\n";
    clf_ << "# CARMEN log exported by doa-sim (docs/replay-format.md): ROBOTLASER1 360-degree\n"
            "# scans resampled to 0.25 degrees, ODOM lines at the odometry rate\n";
  }

  bool open() const { return bin_ && candump_ && gt_ && labels_ && clf_; }

  void OnLidarPacket(std::span<const std::uint8_t> bytes, std::int64_t stamp_ns) override {
    index_.push_back({offset_, stamp_ns});
    bin_.write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    offset_ += bytes.size();
  }

  void OnCanFrame(const can_odom::CanFrame& frame) override {
    std::array<char, can_odom::kMaxCandumpLineChars + 1> line{};
    const std::size_t n = can_odom::FormatCandumpLine(frame, "can0", line);
    candump_.write(line.data(), static_cast<std::streamsize>(n));
    candump_.put('\n');
  }

  void OnGroundTruth(std::int64_t stamp_ns, const Pose2D& pose) override {
    gt_ << FormatTumLine({static_cast<double>(stamp_ns) * 1e-9, pose}) << '\n';
  }

  void OnOdometry(const OdometrySample& sample) override {
    char line[200];
    std::snprintf(line, sizeof line, "ODOM %.6f %.6f %.6f %.6f %.6f 0 %s doa-sim %s",
                  sample.pose.x_m, sample.pose.y_m, sample.pose.yaw_rad, sample.linear_velocity_mps,
                  sample.angular_velocity_radps, CarmenStamp(sample.stamp_ns).c_str(),
                  CarmenStamp(sample.stamp_ns).c_str());
    pending_odom_.push_back({sample.stamp_ns, line});
  }

  void OnFrame(const SimFrame& frame) {
    labels_ << FormatLabelsCsvRow({frame.stamp_ns, frame.degenerate, frame.eigen_ratio}) << '\n';
    // Keep log.clf in time order: odometry lines up to the scan's stamp go first.
    std::size_t flushed = 0;
    while (flushed < pending_odom_.size() && pending_odom_[flushed].first <= frame.stamp_ns) {
      clf_ << pending_odom_[flushed].second << '\n';
      ++flushed;
    }
    pending_odom_.erase(pending_odom_.begin(),
                        pending_odom_.begin() + static_cast<std::ptrdiff_t>(flushed));
    clf_ << FormatCarmenLaserLine(frame.scan, frame.odometry_pose, mount_) << '\n';
  }

  Status Finish(const std::string& meta_text) {
    for (const auto& [stamp, line] : pending_odom_) clf_ << line << '\n';
    pending_odom_.clear();
    for (std::ofstream* f : {&bin_, &candump_, &gt_, &labels_, &clf_}) {
      f->flush();
      if (!*f) return Error{dir_ + ": write failed"};
      f->close();
    }
    if (Status s = m10p::WriteM10pIndexFile(Temp("m10p.index"), index_); !s) return s;
    {
      std::ofstream meta(Temp("meta.txt"), std::ios::trunc);
      meta << meta_text;
      if (!meta) return Error{dir_ + "/meta.txt: write failed"};
    }
    for (const char* name : {"m10p.bin", "m10p.index", "odom.candump", "gt.tum", "labels.csv",
                             "log.clf", "meta.txt"}) {
      std::error_code ec;
      std::filesystem::rename(Temp(name), dir_ + "/" + name, ec);
      if (ec) return Error{dir_ + "/" + name + ": cannot rename: " + ec.message()};
    }
    return Status::Ok();
  }

  static std::string Fixed(double value, int digits) {
    char text[64];
    std::snprintf(text, sizeof text, "%.*f", digits, value);
    return text;
  }

 private:
  std::string Temp(const char* name) const { return dir_ + "/" + name + ".tmp.doa-sim"; }

  std::string dir_;
  Pose2D mount_;
  std::ofstream bin_, candump_, gt_, labels_, clf_;
  std::vector<m10p::PacketRecord> index_;
  std::uint64_t offset_ = 0;
  std::vector<std::pair<std::int64_t, std::string>> pending_odom_;
};

std::string MetaText(const Simulator& sim, const ReplaySummary& summary, double route_length_m) {
  const Scenario& s = sim.scenario();
  const Pose2D start = sim.TruePoseAt(sim.time_origin_ns());
  std::string text = "# doa-sim replay folder (docs/replay-format.md)\n";
  auto add = [&text](const std::string& key, const std::string& value) {
    text += key + "=" + value + "\n";
  };
  auto num = [](double v) { return FolderSink::Fixed(v, 9); };
  add("format_version", "1");
  add("scenario", s.name);
  add("description", s.description);
  add("scenario_file", s.source_path);
  add("world_file", s.world_path);
  add("seed", std::to_string(sim.seed()));
  add("duration_s", num(summary.duration_s));
  add("route_length_m", num(route_length_m));
  add("scans", std::to_string(summary.scans));
  add("degenerate_scans", std::to_string(summary.degenerate_scans));
  add("lidar_packets", std::to_string(summary.lidar_packets));
  add("lidar_bytes", std::to_string(summary.lidar_bytes));
  add("can_frames", std::to_string(summary.can_frames));
  add("ground_truth_samples", std::to_string(summary.ground_truth_samples));
  add("ground_truth_rate_hz", num(kGroundTruthRateHz));
  add("time_origin_ns", std::to_string(sim.time_origin_ns()));
  add("time_origin_s", SecondsText(sim.time_origin_ns()));
  add("start_pose_x_m", num(start.x_m));
  add("start_pose_y_m", num(start.y_m));
  add("start_pose_yaw_rad", num(start.yaw_rad));
  add("lidar_mount_x_m", num(s.lidar.mount.x_m));
  add("lidar_mount_y_m", num(s.lidar.mount.y_m));
  add("lidar_mount_yaw_rad", num(s.lidar.mount.yaw_rad));
  add("m10p_clockwise", s.lidar.clockwise ? "true" : "false");
  add("m10p_angle_offset_deg", num(s.lidar.angle_offset_deg));
  add("m10p_min_range_m", num(s.lidar.min_range_m));
  add("m10p_max_range_m", num(s.lidar.max_range_m));
  add("m10p_rotation_hz", num(s.lidar.rotation_hz));
  add("odometry_track_width_m", num(s.odometry.track_width_m));
  add("odometry_rate_hz", num(s.odometry.rate_hz));
  add("can_interface", "can0");
  add("label_eigen_ratio_threshold", num(s.labels.eigen_ratio_threshold));
  add("label_min_returns", std::to_string(s.labels.min_returns));
  return text;
}

}  // namespace

std::string FormatCarmenLaserLine(const LaserScan& scan, const Pose2D& odometry_pose,
                                  const Pose2D& laser_mount) {
  const float max_range_m = scan.max_range_m;
  // Nearest decoded beam for each grid angle: beams are sorted by angle after a rotation, so
  // index them by their grid cell.
  std::vector<float> grid(kCarmenBeams, 0.0F);
  std::vector<double> best_error(kCarmenBeams, 1e9);
  const double step = 2.0 * kPi / kCarmenBeams;
  for (std::uint32_t i = 0; i < scan.beam_count; ++i) {
    const double a = NormalizeAngleRad(static_cast<double>(scan.angle_rad[i]));
    const double position = (a + kPi) / step;
    for (const double cell : {std::floor(position), std::ceil(position)}) {
      const int k = static_cast<int>(cell) % kCarmenBeams;
      const double error = std::abs(position - cell);
      if (error < best_error[static_cast<std::size_t>(k)]) {
        best_error[static_cast<std::size_t>(k)] = error;
        grid[static_cast<std::size_t>(k)] = scan.range_m[i];
      }
    }
  }
  std::string line = "ROBOTLASER1 0 " + FolderSink::Fixed(-kPi, 6) + " " +
                     FolderSink::Fixed(2.0 * kPi - step, 6) + " " + FolderSink::Fixed(step, 9) +
                     " " + FolderSink::Fixed(static_cast<double>(max_range_m), 2) + " 0.01 0 " +
                     std::to_string(kCarmenBeams);
  for (const float r : grid) {
    // No return → the maximum range (CARMEN's convention), unusable → 0.
    const float value = std::isnan(r) ? 0.0F : (std::isinf(r) ? max_range_m : r);
    line += ' ';
    line += FolderSink::Fixed(static_cast<double>(value), 3);
  }
  const Pose2D laser = Compose(odometry_pose, laser_mount);
  char tail[256];
  std::snprintf(tail, sizeof tail, " 0 %.6f %.6f %.6f %.6f %.6f %.6f 0 0 0 0 0 %s doa-sim %s",
                laser.x_m, laser.y_m, laser.yaw_rad, odometry_pose.x_m, odometry_pose.y_m,
                odometry_pose.yaw_rad, CarmenStamp(scan.first_stamp_ns).c_str(),
                CarmenStamp(scan.first_stamp_ns).c_str());
  line += tail;
  return line;
}

Result<ReplaySummary> WriteReplayFolder(Simulator& sim, const std::string& dir,
                                        const ReplayProgress& progress) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{dir + ": cannot create: " + ec.message()};
  FolderSink sink(dir, sim.scenario().lidar.mount);
  if (!sink.open()) return Error{dir + ": cannot create the replay files"};
  sim.SetTrafficSink(&sink);
  ReplaySummary summary;
  auto frame = std::make_unique<SimFrame>();
  while (sim.Next(*frame)) {
    sink.OnFrame(*frame);
    ++summary.scans;
    summary.degenerate_scans += frame->degenerate ? 1U : 0U;
    if (progress) {
      progress(summary.scans, static_cast<double>(frame->stamp_ns - sim.time_origin_ns()) * 1e-9);
    }
  }
  sim.SetTrafficSink(nullptr);
  const SimStats& stats = sim.stats();
  summary.lidar_packets = stats.lidar_packets;
  summary.lidar_bytes = stats.lidar_bytes;
  summary.can_frames = stats.can_frames;
  summary.ground_truth_samples = stats.ground_truth_samples;
  summary.duration_s = sim.duration_s();
  auto route = Route::Plan(sim.scenario().route);
  summary.route_length_m = route ? route->length_m() : 0.0;
  if (Status s = sink.Finish(MetaText(sim, summary, summary.route_length_m)); !s) return s.error();
  return summary;
}

}  // namespace doa::sim
