#include "daemon/config.h"

#include <fmt/format.h>

#include <cctype>
#include <cstdint>
#include <fstream>
#include <sstream>

#include "daemon/config_table.h"
#include "slam/filter_config_toml.h"

namespace doa::daemon {
namespace {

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
  t.Bool("apply_device_angle_correction", c.apply_device_angle_correction);
  t.Int("min_beams_per_scan", c.min_beams_per_scan, 1, 2048);
  t.Int("read_timeout_ms", c.read_timeout_ms, 1, 1000);
  t.Double("silence_timeout_s", c.silence_timeout_s, 0.05, 60.0);
}

void ReadOdometry(ConfigTable& t, OdometryConfig& c) {
  t.Choice("source", c.source, {"socketcan", "candump"});
  t.String("interface", c.interface);
  t.String("candump_path", c.candump_path);
  t.Choice("candump_pace", c.candump_pace, {"real-time", "as-fast-as-possible"});
  t.Int("candump_start_mono_ns", c.candump_start_mono_ns, 0, INT64_MAX);
  t.Int("candump_origin_ns", c.candump_origin_ns, -1, INT64_MAX);
  if (c.source == "candump" && c.candump_path.empty()) {
    t.Fail("candump_path", "must be set when source = \"candump\"");
  }
  if (c.source == "socketcan" && (c.interface.empty() || c.interface.size() > 15)) {
    t.Fail("interface", "must be a network interface name of 1 to 15 characters");
  }
  t.Double("effective_track_width_m", c.effective_track_width_m, 0.05, 10.0);
  t.Double("left_scale", c.left_scale, 0.5, 2.0);
  t.Double("right_scale", c.right_scale, 0.5, 2.0);
  t.Double("max_wheel_speed_mps", c.max_wheel_speed_mps, 0.1, 50.0);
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

void ReadDoa(ConfigTable& t, DoaConfig& c) {
  t.Choice("source", c.source, {"off", "hessian", "network"});
  t.Double("hessian_threshold", c.hessian_threshold, 0.0, 1.0);
  t.String("weights", c.weights);
  t.Choice("engine", c.engine, {"float", "fixed"});
  if (c.source == "network" && c.weights.empty()) t.Fail("weights", "must name a .doaw file");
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
  t.Bool("resume", c.resume);
  t.Int("keep_runs", c.keep_runs, 1, 10000);
}

void ReadControl(ConfigTable& t, ControlConfig& c) {
  t.Int("max_output_bytes", c.max_output_bytes, 4096, 16 << 20);
  t.Int("commands_per_poll", c.commands_per_poll, 1, 1024);
  t.Double("idle_timeout_s", c.idle_timeout_s, 0.0, 86400.0);
  t.Double("save_map_min_interval_s", c.save_map_min_interval_s, 0.0, 3600.0);
  t.Int("max_pending_saves", c.max_pending_saves, 1, 16);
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

void ReadDaemon(ConfigTable& t, DaemonConfig& c) {
  std::int64_t seed = static_cast<std::int64_t>(c.seed);
  t.Int("seed", seed, 0, INT64_MAX);
  c.seed = static_cast<std::uint64_t>(seed);
  t.Choice("log_level", c.log_level, {"trace", "debug", "info", "warn", "error", "off"});
  t.Double("watchdog_fraction", c.watchdog_fraction, 0.05, 0.9);
  t.Double("shutdown_timeout_s", c.shutdown_timeout_s, 0.1, 600.0);
}

// The filter's own reader names the key but not its line; find the line of the dotted key it
// names ("slam.matcher.sigma") in the parsed document and put it where the message starts.
Error WithLine(const Error& error, const toml::table& document, const std::string& source) {
  const std::string& message = error.message;
  const std::size_t start = message.find("slam.");
  if (start == std::string::npos) return error;
  std::size_t end = start;
  while (end < message.size() && (std::isalnum(static_cast<unsigned char>(message[end])) != 0 ||
                                  message[end] == '_' || message[end] == '.')) {
    ++end;
  }
  const toml::node* found = nullptr;
  const toml::table* table = &document;
  std::string_view path(message.data() + start, end - start);
  while (!path.empty() && table != nullptr) {
    const std::size_t dot = path.find('.');
    const toml::node* node = table->get(path.substr(0, dot));
    if (node == nullptr) break;
    found = node;
    table = node->as_table();
    path = dot == std::string_view::npos ? std::string_view() : path.substr(dot + 1);
  }
  if (found == nullptr || found->source().begin.line == 0) return error;
  std::string rest = message;
  if (rest.starts_with(source + ": ")) rest.erase(0, source.size() + 2);
  return Error{fmt::format("{}:{}: {}", source, found->source().begin.line, rest)};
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
  DaemonConfig config;
  if (Status status = OverlayConfig(text, source_name, config); !status) return status.error();
  return config;
}

Status OverlayConfig(const std::string& text, const std::string& source_name,
                     DaemonConfig& config) {
  toml::table document;
  try {
    document = toml::parse(text, source_name);
  } catch (const toml::parse_error& error) {
    return Error{fmt::format("{}:{}:{}: {}", source_name, error.source().begin.line,
                             error.source().begin.column, error.description())};
  }
  ConfigTable root(&document, "", source_name);
  ReadSection(root, "lidar", [&](ConfigTable& t) { ReadLidar(t, config.lidar); });
  ReadSection(root, "odometry", [&](ConfigTable& t) { ReadOdometry(t, config.odometry); });
  ReadSection(root, "sync", [&](ConfigTable& t) { ReadSync(t, config.sync); });
  ReadSection(root, "queues", [&](ConfigTable& t) { ReadQueues(t, config.queues); });
  ReadSection(root, "doa", [&](ConfigTable& t) { ReadDoa(t, config.doa); });
  ReadSection(root, "output", [&](ConfigTable& t) { ReadOutput(t, config.output); });
  ReadSection(root, "control", [&](ConfigTable& t) { ReadControl(t, config.control); });
  ReadSection(root, "realtime", [&](ConfigTable& t) { ReadRealtime(t, config.realtime); });
  ReadSection(root, "liveview", [&](ConfigTable& t) { ReadLiveViewConfig(t, config.liveview); });
  ReadSection(root, "record", [&](ConfigTable& t) { ReadRecordConfig(t, config.record); });
  ReadSection(root, "daemon", [&](ConfigTable& t) { ReadDaemon(t, config); });
  root.Skip("slam");  // below
  if (Status status = root.Finish(); !status) return status.error();
  if (Status status = slam::ApplyFilterConfigToml(text, source_name, config.filter); !status) {
    return WithLine(status.error(), document, source_name);
  }
  return Status::Ok();
}

Result<DaemonConfig> LoadConfig(const std::string& path) {
  std::ifstream file(path);
  if (!file) return Error{"cannot open configuration " + path};
  std::stringstream buffer;
  buffer << file.rdbuf();
  return ParseConfig(buffer.str(), path);
}

}  // namespace doa::daemon
