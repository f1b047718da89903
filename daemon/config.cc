#include "daemon/config.h"

#include <fmt/format.h>

#include <fstream>
#include <numbers>
#include <sstream>

#include "daemon/config_table.h"

namespace doa::daemon {
namespace {

constexpr double kPi = std::numbers::pi;

void ReadLidar(ConfigTable& t, LidarConfig& c) {
  t.Choice("source", c.source, {"serial", "fd"});
  t.String("device", c.device);
  if (c.device.empty()) t.Fail("device", "must name a port or a file");
  t.Int("baud", c.baud, 1200, 4'000'000);
  t.Bool("clockwise", c.clockwise);
  t.Double("angle_offset_deg", c.angle_offset_deg, -360.0, 360.0);
  t.Float("min_range_m", c.min_range_m, 0.0, 100.0);
  t.Float("max_range_m", c.max_range_m, 0.01, 100.0);
  if (c.max_range_m <= c.min_range_m) t.Fail("max_range_m", "must be larger than min_range_m");
  t.Bool("high_reflection_mode", c.high_reflection_mode);
  t.Int("read_timeout_ms", c.read_timeout_ms, 1, 1000);
  t.Double("silence_timeout_s", c.silence_timeout_s, 0.05, 60.0);
  t.Double("reopen_min_s", c.reopen_min_s, 0.01, 60.0);
  t.Double("reopen_max_s", c.reopen_max_s, 0.01, 600.0);
  if (c.reopen_max_s < c.reopen_min_s) t.Fail("reopen_max_s", "must be >= reopen_min_s");
}

void ReadOdometry(ConfigTable& t, OdometryConfig& c) {
  t.Choice("source", c.source, {"socketcan", "candump"});
  t.String("interface", c.interface);
  t.String("candump_path", c.candump_path);
  t.Choice("candump_pace", c.candump_pace, {"real-time", "as-fast-as-possible"});
  if (c.source == "candump" && c.candump_path.empty()) {
    t.Fail("candump_path", "must be set when source = \"candump\"");
  }
  if (c.source == "socketcan" && (c.interface.empty() || c.interface.size() > 15)) {
    t.Fail("interface", "must be a network interface name of 1 to 15 characters");
  }
  t.Double("track_width_m", c.track_width_m, 0.05, 5.0);
  t.Double("max_step_m", c.max_step_m, 0.001, 100.0);
  t.Int("read_timeout_ms", c.read_timeout_ms, 1, 1000);
  t.Double("silence_timeout_s", c.silence_timeout_s, 0.02, 60.0);
}

void ReadSync(ConfigTable& t, SyncConfig& c) {
  t.Int("odometry_ring", c.odometry_ring, 16, 1 << 20);
  t.Double("max_odometry_wait_s", c.max_odometry_wait_s, 0.0, 10.0);
  t.Choice("late_odometry", c.late_odometry, {"drop", "extrapolate"});
  t.Double("max_extrapolation_s", c.max_extrapolation_s, 0.0, 10.0);
}

void ReadQueues(ConfigTable& t, QueueConfig& c) {
  t.Int("scan_capacity", c.scan_capacity, 1, 256);
  t.Choice("scan_full", c.scan_full, {"drop-oldest", "drop-newest"});
  t.Int("odometry_capacity", c.odometry_capacity, 4, 1 << 16);
  t.Choice("odometry_full", c.odometry_full, {"drop-oldest", "drop-newest"});
}

void ReadMotion(ConfigTable& t, slam::MotionNoise& c) {
  t.Double("srr", c.srr, 0.0, 10.0);
  t.Double("srt", c.srt, 0.0, 10.0);
  t.Double("str", c.str, 0.0, 10.0);
  t.Double("stt", c.stt, 0.0, 10.0);
}

void ReadMatcher(ConfigTable& t, slam::MatcherConfig& c) {
  t.Double("sigma", c.sigma, 1e-6, 10.0);
  std::int64_t kernel_size = c.kernel_size;
  t.Int("kernel_size", kernel_size, 0, 10);
  c.kernel_size = static_cast<int>(kernel_size);
  t.Double("lstep_m", c.lstep_m, 1e-6, 10.0);
  t.Double("astep_rad", c.astep_rad, 1e-6, kPi);
  std::int64_t iterations = c.iterations;
  t.Int("iterations", iterations, 0, 100);
  c.iterations = static_cast<int>(iterations);
  t.Double("lsigma", c.lsigma, 1e-6, 100.0);
  std::int64_t lskip = c.lskip;
  t.Int("lskip", lskip, 0, 100);
  c.lskip = static_cast<int>(lskip);
  t.Double("minimum_score", c.minimum_score, 0.0, 1e6);
  std::int64_t beam_step = c.beam_step;
  t.Int("beam_step", beam_step, 1, 100);
  c.beam_step = static_cast<int>(beam_step);
  t.Double("free_cell_ratio", c.free_cell_ratio, 0.0, 10.0);
  t.Double("hessian_step_m", c.hessian_step_m, 1e-6, 1.0);
  t.Double("hessian_step_rad", c.hessian_step_rad, 1e-6, 1.0);
}

void ReadSlam(ConfigTable& t, SlamConfig& c) {
  slam::FilterConfig& f = c.filter;
  std::int64_t particles = f.particles;
  t.Int("particles", particles, 1, 1000);
  f.particles = static_cast<int>(particles);
  std::int64_t seed = static_cast<std::int64_t>(c.seed);
  t.Int("seed", seed, 0, INT64_MAX);
  c.seed = static_cast<std::uint64_t>(seed);
  t.Double("delta_m", f.delta_m, 0.005, 1.0);
  t.Double("max_range_m", f.max_range_m, 0.0, 100.0);
  t.Double("max_urange_m", f.max_urange_m, 0.0, 100.0);
  t.Bool("no_return_clears", f.no_return_clears);
  std::int64_t register_beam_step = f.register_beam_step;
  t.Int("register_beam_step", register_beam_step, 1, 100);
  f.register_beam_step = static_cast<int>(register_beam_step);
  t.Double("linear_update_m", f.linear_update_m, 0.0, 100.0);
  t.Double("angular_update_rad", f.angular_update_rad, 0.0, 2.0 * kPi);
  t.Double("temporal_update_s", f.temporal_update_s, -1.0, 3600.0);
  t.Double("resample_threshold", f.resample_threshold, 0.0, 1.0);
  t.Double("ogain", f.ogain, 1e-3, 1e3);
  std::string fusion =
      f.fusion == slam::FusionMode::kCentroidShift ? "centroid-shift" : "covariance-weighted";
  t.Choice("fusion", fusion, {"centroid-shift", "covariance-weighted"});
  f.fusion = fusion == "centroid-shift" ? slam::FusionMode::kCentroidShift
                                        : slam::FusionMode::kCovarianceWeighted;
  t.Double("fusion_covariance_floor_m2", f.fusion_covariance_floor_m2, 0.0, 1.0);
  std::int64_t workers = f.worker_threads;
  t.Int("worker_threads", workers, 0, 16);
  f.worker_threads = static_cast<int>(workers);
  t.Choice("doa", c.doa, {"off", "hessian", "network"});
  t.Double("hessian_threshold", c.hessian_threshold, 0.0, 1.0);
  t.String("weights", c.weights);
  t.Choice("engine", c.engine, {"float", "fixed"});
  if (c.doa == "network" && c.weights.empty()) t.Fail("weights", "must name a .doaw file");
  t.Double("laser_x_m", c.laser_mount.x_m, -10.0, 10.0);
  t.Double("laser_y_m", c.laser_mount.y_m, -10.0, 10.0);
  t.Double("laser_yaw_rad", c.laser_mount.yaw_rad, -kPi, kPi);
  f.laser_mount = c.laser_mount;
}

void ReadOutput(ConfigTable& t, OutputConfig& c) {
  t.String("socket_path", c.socket_path);
  // sockaddr_un::sun_path holds 108 bytes including the terminator.
  if (c.socket_path.size() > 107) t.Fail("socket_path", "is longer than 107 bytes");
  t.Int("socket_mode", c.socket_mode, 0, 0777);
  t.Int("max_clients", c.max_clients, 1, 64);
  t.String("state_dir", c.state_dir);
  if (c.state_dir.empty()) t.Fail("state_dir", "must name a directory");
  t.String("map_name", c.map_name);
  if (c.map_name.empty() || c.map_name.find('/') != std::string::npos) {
    t.Fail("map_name", "must be a plain file name without '/'");
  }
  t.Double("map_save_period_s", c.map_save_period_s, 0.0, 86400.0);
  t.Bool("write_trajectory", c.write_trajectory);
  t.Double("status_period_s", c.status_period_s, 0.1, 3600.0);
  t.Bool("status_log", c.status_log);
  t.Double("odometry_pose_rate_hz", c.odometry_pose_rate_hz, 1.0, 1000.0);
}

void ReadThread(ConfigTable& t, ThreadSettings& c) {
  t.Choice("policy", c.policy, {"fifo", "other"});
  t.Int("priority", c.priority, 0, 99);
  t.Int("cpu", c.cpu, -1, 1023);
  if (c.policy == "fifo" && c.priority < 1) t.Fail("priority", "must be 1..99 for \"fifo\"");
  if (c.policy == "other" && c.priority != 0) t.Fail("priority", "must be 0 for \"other\"");
}

void ReadRealtime(ConfigTable& t, RealtimeConfig& c) {
  t.Bool("mlockall", c.mlockall);
  t.Choice("on_failure", c.on_failure, {"warn", "fail"});
  for (auto [name, settings] : {std::pair<const char*, ThreadSettings*>{"lidar", &c.lidar},
                                {"odometry", &c.odometry},
                                {"slam", &c.slam},
                                {"io", &c.io}}) {
    ConfigTable thread = t.Table(name);
    ReadThread(thread, *settings);
    t.Adopt(thread.Finish());
  }
}

void ReadSlamTables(ConfigTable& t, SlamConfig& c) {
  ReadSlam(t, c);
  ConfigTable motion = t.Table("motion");
  ReadMotion(motion, c.filter.motion);
  t.Adopt(motion.Finish());
  ConfigTable matcher = t.Table("matcher");
  ReadMatcher(matcher, c.filter.matcher);
  t.Adopt(matcher.Finish());
}

void ReadService(ConfigTable& t, DaemonConfig& c) {
  t.Double("watchdog_fraction", c.watchdog_fraction, 0.05, 0.9);
  t.Double("shutdown_timeout_s", c.shutdown_timeout_s, 0.1, 600.0);
}

// Reads one named table with `read`, then rejects its unknown keys.
template <class Reader>
void ReadSection(ConfigTable& root, const char* name, Reader&& read) {
  ConfigTable table = root.Table(name);
  read(table);
  root.Adopt(table.Finish());
}

}  // namespace

Result<DaemonConfig> ParseConfig(const std::string& text, const std::string& source_name) {
  toml::table document;
  try {
    document = toml::parse(text, source_name);
  } catch (const toml::parse_error& error) {
    return Error{fmt::format("{}:{}:{}: {}", source_name, error.source().begin.line,
                             error.source().begin.column, error.description())};
  }
  DaemonConfig config;
  ConfigTable root(&document, "", source_name);
  ReadSection(root, "lidar", [&](ConfigTable& t) { ReadLidar(t, config.lidar); });
  ReadSection(root, "odometry", [&](ConfigTable& t) { ReadOdometry(t, config.odometry); });
  ReadSection(root, "sync", [&](ConfigTable& t) { ReadSync(t, config.sync); });
  ReadSection(root, "queues", [&](ConfigTable& t) { ReadQueues(t, config.queues); });
  ReadSection(root, "slam", [&](ConfigTable& t) { ReadSlamTables(t, config.slam); });
  ReadSection(root, "output", [&](ConfigTable& t) { ReadOutput(t, config.output); });
  ReadSection(root, "realtime", [&](ConfigTable& t) { ReadRealtime(t, config.realtime); });
  ReadSection(root, "log", [&](ConfigTable& t) {
    t.Choice("level", config.log_level, {"trace", "debug", "info", "warn", "error", "off"});
  });
  ReadSection(root, "service", [&](ConfigTable& t) { ReadService(t, config); });
  if (Status status = root.Finish(); !status) return status.error();
  if (Status status = slam::ValidateFilterConfig(config.slam.filter); !status) {
    return Error{fmt::format("{}: slam: {}", source_name, status.error().message)};
  }
  return config;
}

Result<DaemonConfig> LoadConfig(const std::string& path) {
  std::ifstream file(path);
  if (!file) return Error{"cannot open configuration " + path};
  std::stringstream buffer;
  buffer << file.rdbuf();
  return ParseConfig(buffer.str(), path);
}

}  // namespace doa::daemon
