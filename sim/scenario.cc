#include "sim/scenario.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include "common/source_paths.h"

namespace doa::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

std::string LineOf(const toml::node& node) { return std::to_string(node.source().begin.line); }

// One TOML table with the keys it has consumed, so unused (unknown) keys can be reported.
class Section {
 public:
  Section(const toml::table& table, std::string label, const std::string& file)
      : table_(table), label_(std::move(label)), file_(file) {}

  Status Number(const char* key, double& out, double min, double max) {
    const toml::node* node = Use(key);
    if (node == nullptr) return Status::Ok();
    double value = 0.0;
    if (const auto* f = node->as_floating_point()) {
      value = f->get();
    } else if (const auto* i = node->as_integer()) {
      value = static_cast<double>(i->get());
    } else {
      return Fail(*node, std::string(key) + " must be a number");
    }
    if (!(value >= min && value <= max)) {
      return Fail(*node, std::string(key) + " must be in [" + Format(min) + ", " + Format(max) +
                             "], got " + Format(value));
    }
    out = value;
    return Status::Ok();
  }

  Status Degrees(const char* key, double& out_rad, double min_deg, double max_deg) {
    double deg = out_rad / kDegToRad;
    if (Status s = Number(key, deg, min_deg, max_deg); !s) return s;
    out_rad = deg * kDegToRad;
    return Status::Ok();
  }

  Status OptionalDegrees(const char* key, std::optional<double>& out_rad) {
    if (table_.get(key) == nullptr) return Status::Ok();
    double rad = 0.0;
    if (Status s = Degrees(key, rad, -360.0, 360.0); !s) return s;
    out_rad = rad;
    return Status::Ok();
  }

  template <class Int>
  Status Integer(const char* key, Int& out, std::int64_t min, std::int64_t max) {
    const toml::node* node = Use(key);
    if (node == nullptr) return Status::Ok();
    const auto* i = node->as_integer();
    if (i == nullptr) return Fail(*node, std::string(key) + " must be an integer");
    if (i->get() < min || i->get() > max) {
      return Fail(*node, std::string(key) + " must be in [" + std::to_string(min) + ", " +
                             std::to_string(max) + "], got " + std::to_string(i->get()));
    }
    out = static_cast<Int>(i->get());
    return Status::Ok();
  }

  Status Bool(const char* key, bool& out) {
    const toml::node* node = Use(key);
    if (node == nullptr) return Status::Ok();
    const auto* b = node->as_boolean();
    if (b == nullptr) return Fail(*node, std::string(key) + " must be true or false");
    out = b->get();
    return Status::Ok();
  }

  Status String(const char* key, std::string& out) {
    const toml::node* node = Use(key);
    if (node == nullptr) return Status::Ok();
    const auto* s = node->as_string();
    if (s == nullptr) return Fail(*node, std::string(key) + " must be a string");
    out = s->get();
    return Status::Ok();
  }

  // An array of [x, y] pairs.
  Status Points(const char* key, std::vector<Vec2>& out) {
    const toml::node* node = Use(key);
    if (node == nullptr) return Status::Ok();
    const auto* array = node->as_array();
    if (array == nullptr) return Fail(*node, std::string(key) + " must be an array of [x, y]");
    out.clear();
    for (const toml::node& item : *array) {
      Vec2 p;
      if (Status s = Point(item, key, p); !s) return s;
      out.push_back(p);
    }
    return Status::Ok();
  }

  Status Pair(const char* key, Vec2& out) {
    const toml::node* node = Use(key);
    if (node == nullptr) return Status::Ok();
    return Point(*node, key, out);
  }

  bool Has(const char* key) const { return table_.get(key) != nullptr; }
  const toml::node* Use(const char* key) {
    const toml::node* node = table_.get(key);
    if (node != nullptr) used_.insert(key);
    return node;
  }

  // Every key must have been consumed: anything else is a typo or an unsupported option.
  Status Finish() const {
    for (const auto& [key, node] : table_) {
      if (used_.count(std::string(key.str())) == 0) {
        return Fail(node, "unknown key '" + std::string(key.str()) + "'");
      }
    }
    return Status::Ok();
  }

  Status Fail(const toml::node& node, const std::string& what) const {
    return Error{file_ + ":" + LineOf(node) + ": " + label_ + what};
  }

 private:
  Status Point(const toml::node& item, const char* key, Vec2& p) const {
    const auto* pair = item.as_array();
    if (pair == nullptr || pair->size() != 2) {
      return Fail(item, std::string(key) + ": each point must be [x, y]");
    }
    double xy[2];
    for (std::size_t i = 0; i < 2; ++i) {
      const toml::node* v = pair->get(i);
      if (const auto* f = v != nullptr ? v->as_floating_point() : nullptr) {
        xy[i] = f->get();
      } else if (const auto* n = v != nullptr ? v->as_integer() : nullptr) {
        xy[i] = static_cast<double>(n->get());
      } else {
        return Fail(item, std::string(key) + ": coordinates must be numbers");
      }
    }
    p = {xy[0], xy[1]};
    return Status::Ok();
  }

  static std::string Format(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

  const toml::table& table_;
  std::string label_;
  const std::string& file_;
  std::set<std::string> used_;
};

// Returns the sub-table `key` of `root` (absent: nullptr; not a table: error).
Result<const toml::table*> SubTable(Section& root, const char* key) {
  const toml::node* node = root.Use(key);
  if (node == nullptr) return static_cast<const toml::table*>(nullptr);
  if (!node->is_table())
    return root.Fail(*node, std::string("[") + key + "] must be a table").error();
  return node->as_table();
}

#define DOA_TRY(expr)              \
  do {                             \
    if (Status s_ = (expr); !s_) { \
      return s_.error();           \
    }                              \
  } while (false)

Status ParseRoute(const toml::table& table, const std::string& file, RouteSpec& route) {
  Section s(table, "[route] ", file);
  DOA_TRY(s.Points("waypoints", route.waypoints));
  DOA_TRY(s.OptionalDegrees("start_yaw_deg", route.start_yaw_rad));
  DOA_TRY(s.OptionalDegrees("final_yaw_deg", route.final_yaw_rad));
  DOA_TRY(s.Integer("laps", route.laps, 1, 1000));
  DOA_TRY(s.Number("start_dwell_s", route.start_dwell_s, 0.0, 3600.0));
  DOA_TRY(s.Number("end_dwell_s", route.end_dwell_s, 0.0, 3600.0));
  MotionLimits& m = route.limits;
  DOA_TRY(s.Number("speed_mps", m.speed_mps, 0.01, 5.0));
  DOA_TRY(s.Number("linear_accel_mps2", m.linear_accel_mps2, 0.01, 10.0));
  DOA_TRY(s.Number("angular_speed_radps", m.angular_speed_radps, 0.01, 10.0));
  DOA_TRY(s.Number("angular_accel_radps2", m.angular_accel_radps2, 0.01, 50.0));
  DOA_TRY(s.Number("corner_radius_m", m.corner_radius_m, 0.0, 100.0));
  return s.Finish();
}

Status ParseLidar(const toml::table& table, const std::string& file, LidarConfig& lidar) {
  Section s(table, "[lidar] ", file);
  DOA_TRY(s.Number("rotation_hz", lidar.rotation_hz, 5.0, 20.0));
  DOA_TRY(s.Number("points_per_second", lidar.points_per_second, 1000.0, 30000.0));
  DOA_TRY(s.Number("range_noise_m", lidar.range_noise_m, 0.0, 1.0));
  DOA_TRY(s.Number("range_noise_per_m", lidar.range_noise_per_m, 0.0, 0.1));
  DOA_TRY(s.Number("detect_range_m", lidar.detect_range_m, 0.5, 60.0));
  DOA_TRY(s.Number("dropout_probability", lidar.dropout_probability, 0.0, 1.0));
  DOA_TRY(s.Number("min_range_m", lidar.min_range_m, 0.0, 10.0));
  DOA_TRY(s.Number("max_range_m", lidar.max_range_m, 0.5, 65.0));
  DOA_TRY(s.Number("packet_phase_deg", lidar.packet_phase_deg, 0.0, 359.99));
  DOA_TRY(s.Bool("clockwise", lidar.clockwise));
  DOA_TRY(s.Number("angle_offset_deg", lidar.angle_offset_deg, -360.0, 360.0));
  DOA_TRY(s.Integer("motor_speed", lidar.motor_speed, 0, 65535));
  DOA_TRY(s.Number("baud", lidar.baud, 9600.0, 4'000'000.0));
  DOA_TRY(s.Number("latency_s", lidar.latency_s, 0.0, 1.0));
  DOA_TRY(s.Number("latency_jitter_s", lidar.latency_jitter_s, 0.0, 0.1));
  DOA_TRY(s.Number("mount_x_m", lidar.mount.x_m, -5.0, 5.0));
  DOA_TRY(s.Number("mount_y_m", lidar.mount.y_m, -5.0, 5.0));
  DOA_TRY(s.Degrees("mount_yaw_deg", lidar.mount.yaw_rad, -180.0, 180.0));
  DOA_TRY(s.Finish());
  if (Status valid = ValidateLidarConfig(lidar); !valid) {
    return Error{file + ": [lidar] " + valid.error().message};
  }
  return Status::Ok();
}

Status ParseOdometry(const toml::table& table, const std::string& file, OdometryConfig& odom) {
  Section s(table, "[odometry] ", file);
  DOA_TRY(s.Number("track_width_m", odom.track_width_m, 0.05, 5.0));
  DOA_TRY(s.Number("track_width_error", odom.track_width_error, -0.5, 0.5));
  DOA_TRY(s.Number("left_scale_error", odom.left_scale_error, -0.2, 0.2));
  DOA_TRY(s.Number("right_scale_error", odom.right_scale_error, -0.2, 0.2));
  DOA_TRY(s.Number("slip_sigma", odom.slip_sigma, 0.0, 0.5));
  DOA_TRY(s.Number("rate_hz", odom.rate_hz, 1.0, 1000.0));
  DOA_TRY(s.Number("state_rate_hz", odom.state_rate_hz, 0.1, 1000.0));
  DOA_TRY(s.Integer("initial_left_mm", odom.initial_left_mm, INT32_MIN, INT32_MAX));
  DOA_TRY(s.Integer("initial_right_mm", odom.initial_right_mm, INT32_MIN, INT32_MAX));
  DOA_TRY(s.Number("latency_s", odom.latency_s, 0.0, 1.0));
  DOA_TRY(s.Number("latency_jitter_s", odom.latency_jitter_s, 0.0, 0.1));
  DOA_TRY(s.Number("battery_voltage_v", odom.battery_voltage_v, 0.0, 6553.5));
  return s.Finish();
}

Status ParseLabels(const toml::table& table, const std::string& file, LabelConfig& labels) {
  Section s(table, "[labels] ", file);
  DOA_TRY(s.Number("eigen_ratio_threshold", labels.eigen_ratio_threshold, 0.0, 1.0));
  DOA_TRY(s.Integer("min_returns", labels.min_returns, 0, 100000));
  return s.Finish();
}

Status ParseRegions(const toml::node& node, const std::string& file, std::vector<Region>& out) {
  const auto* array = node.as_array();
  if (array == nullptr || !array->is_array_of_tables()) {
    return Error{file + ":" + LineOf(node) + ": region must be an array of tables ([[region]])"};
  }
  for (const toml::node& item : *array) {
    Section s(*item.as_table(), "[[region]] ", file);
    Region region;
    if (!s.Has("name") || !s.Has("min") || !s.Has("max")) {
      return s.Fail(item, "needs name, min = [x, y] and max = [x, y]");
    }
    DOA_TRY(s.String("name", region.name));
    DOA_TRY(s.Pair("min", region.min));
    DOA_TRY(s.Pair("max", region.max));
    DOA_TRY(s.String("expect", region.expect));
    DOA_TRY(s.Finish());
    if (region.min.x >= region.max.x || region.min.y >= region.max.y) {
      return s.Fail(item, "min must be below max in x and y");
    }
    if (!region.expect.empty() && region.expect != "degenerate" &&
        region.expect != "non-degenerate") {
      return s.Fail(item, "expect must be \"degenerate\" or \"non-degenerate\"");
    }
    out.push_back(region);
  }
  return Status::Ok();
}

Result<Scenario> ParseScenarioTable(const toml::table& root, const std::string& path) {
  Scenario scenario;
  scenario.source_path = path;
  scenario.name = std::filesystem::path(path).stem().string();
  Section s(root, "", path);
  DOA_TRY(s.String("name", scenario.name));
  DOA_TRY(s.String("description", scenario.description));
  DOA_TRY(s.Integer("seed", scenario.seed, 0, INT64_MAX));
  DOA_TRY(s.Number("time_origin_s", scenario.time_origin_s, 0.0, 4e9));
  if (!s.Has("world")) return Error{path + ": missing key 'world' (path of the world file)"};
  DOA_TRY(s.String("world", scenario.world_path));
  const std::filesystem::path world_path =
      std::filesystem::path(path).parent_path() / scenario.world_path;
  scenario.world_path = world_path.lexically_normal().string();

  auto route = SubTable(s, "route");
  if (!route) return route.error();
  if (*route == nullptr) return Error{path + ": missing table [route]"};
  DOA_TRY(ParseRoute(**route, path, scenario.route));
  for (const auto& [key, parse] :
       {std::pair<const char*, std::function<Status(const toml::table&)>>{
            "lidar", [&](const toml::table& t) { return ParseLidar(t, path, scenario.lidar); }},
        {"odometry",
         [&](const toml::table& t) { return ParseOdometry(t, path, scenario.odometry); }},
        {"labels", [&](const toml::table& t) { return ParseLabels(t, path, scenario.labels); }}}) {
    auto table = SubTable(s, key);
    if (!table) return table.error();
    if (*table != nullptr) DOA_TRY(parse(**table));
  }
  if (const toml::node* regions = s.Use("region")) {
    DOA_TRY(ParseRegions(*regions, path, scenario.regions));
  }
  DOA_TRY(s.Finish());

  auto world = LoadWorldFile(scenario.world_path);
  if (!world) return Error{path + ": world: " + world.error().message};
  scenario.world = std::move(*world);
  // Plan once here so a bad route is reported when the scenario loads.
  if (auto planned = Route::Plan(scenario.route); !planned) {
    return Error{path + ": " + planned.error().message};
  }
  return scenario;
}

#undef DOA_TRY

}  // namespace

Result<Scenario> ParseScenario(const std::string& text, const std::string& path) {
#if TOML_EXCEPTIONS
  // Debian's toml++ is built with exceptions: the parse error is caught right here, at the edge.
  try {
    const toml::table root = toml::parse(text, path);
    return ParseScenarioTable(root, path);
  } catch (const toml::parse_error& e) {
    return Error{path + ":" + std::to_string(e.source().begin.line) + ": " +
                 std::string(e.description())};
  }
#else
  toml::parse_result parsed = toml::parse(text, path);
  if (!parsed) {
    const toml::parse_error& e = parsed.error();
    return Error{path + ":" + std::to_string(e.source().begin.line) + ": " +
                 std::string(e.description())};
  }
  return ParseScenarioTable(parsed.table(), path);
#endif
}

Result<Scenario> LoadScenarioFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return Error{"cannot open scenario file " + path};
  if (std::filesystem::file_size(path, ec) > (1u << 20)) return Error{path + ": larger than 1 MiB"};
  std::ifstream file(path);
  if (!file) return Error{"cannot open scenario file " + path};
  std::stringstream buffer;
  buffer << file.rdbuf();
  return ParseScenario(buffer.str(), path);
}

std::string ScenarioDirectory() {
  if (const char* dir = std::getenv("DOA_SCENARIO_DIR"); dir != nullptr && *dir != '\0') return dir;
  return std::string(doa::SourceDirectory()) + "/sim/scenarios";
}

std::vector<std::string> ListScenarios() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(ScenarioDirectory(), ec)) {
    if (entry.path().extension() == ".toml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

Result<Scenario> LoadScenario(const std::string& name_or_path) {
  const bool looks_like_path =
      name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".toml");
  if (looks_like_path) return LoadScenarioFile(name_or_path);
  const std::string path = ScenarioDirectory() + "/" + name_or_path + ".toml";
  if (!std::filesystem::exists(path)) {
    std::string known;
    for (const std::string& n : ListScenarios()) known += (known.empty() ? "" : ", ") + n;
    return Error{"unknown scenario '" + name_or_path + "' (known: " + known + ")"};
  }
  return LoadScenarioFile(path);
}

}  // namespace doa::sim
