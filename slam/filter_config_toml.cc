#include "slam/filter_config_toml.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <fstream>
#include <sstream>

namespace doa::slam {

namespace {

struct Binder {
  Binder(const toml::table& t, std::string p, std::string s)
      : table(t), prefix(std::move(p)), source(std::move(s)) {}
  const toml::table& table;
  std::string prefix;
  std::string source;
  Status status = Status::Ok();
  std::vector<std::string> known;

  template <class T>
  void Bind(const char* key, T& field) {
    known.emplace_back(key);
    if (!status.ok()) return;
    const toml::node* node = table.get(key);
    if (node == nullptr) return;
    const std::string name = prefix + key;
    if constexpr (std::is_same_v<T, bool>) {
      if (auto v = node->value_exact<bool>()) {
        field = *v;
        return;
      }
      status = Error{fmt::format("{}: {} must be true or false", source, name)};
    } else if constexpr (std::is_integral_v<T>) {
      if (auto v = node->value_exact<std::int64_t>()) {
        if (*v < -1'000'000 || *v > 1'000'000) {
          status = Error{fmt::format("{}: {} is out of range ({})", source, name, *v)};
          return;
        }
        field = static_cast<T>(*v);
        return;
      }
      status = Error{fmt::format("{}: {} must be an integer", source, name)};
    } else {
      if (auto v = node->value<double>()) {  // integers are accepted for floating keys
        field = *v;
        return;
      }
      status = Error{fmt::format("{}: {} must be a number", source, name)};
    }
  }

  void RejectUnknown(std::initializer_list<const char*> sub_tables) {
    if (!status.ok()) return;
    for (const auto& [key, node] : table) {
      const std::string k(key.str());
      bool ok = std::find(known.begin(), known.end(), k) != known.end();
      for (const char* sub : sub_tables) ok = ok || (k == sub && node.is_table());
      if (!ok) {
        status = Error{fmt::format("{}: unknown key {}{}", source, prefix, k)};
        return;
      }
    }
  }
};

const toml::table& SubTable(const toml::table& parent, const char* key) {
  static const toml::table kEmpty;
  const toml::table* t = parent[key].as_table();
  return t != nullptr ? *t : kEmpty;
}

}  // namespace

Status ApplyFilterConfigToml(std::string_view toml_text, std::string_view source_name,
                             FilterConfig& config) {
  // toml++ reports syntax errors by exception (its default build); they stop here.
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& err) {
    return Error{fmt::format("{}:{}: {}", source_name, err.source().begin.line, err.description())};
  }
  const toml::table& slam = SubTable(root, "slam");
  const std::string source(source_name);
  FilterConfig c = config;

  Binder top{slam, "slam.", source};
  top.Bind("particles", c.particles);
  top.Bind("delta_m", c.delta_m);
  top.Bind("max_range_m", c.max_range_m);
  top.Bind("max_urange_m", c.max_urange_m);
  top.Bind("no_return_clears", c.no_return_clears);
  top.Bind("register_beam_step", c.register_beam_step);
  top.Bind("linear_update_m", c.linear_update_m);
  top.Bind("angular_update_rad", c.angular_update_rad);
  top.Bind("temporal_update_s", c.temporal_update_s);
  top.Bind("resample_threshold", c.resample_threshold);
  top.Bind("ogain", c.ogain);
  top.Bind("fusion_covariance_floor_m2", c.fusion_covariance_floor_m2);
  top.Bind("fusion_score_tolerance", c.fusion_score_tolerance);
  top.Bind("temper_likelihood", c.temper_likelihood);
  top.Bind("worker_threads", c.worker_threads);
  top.Bind("keep_trajectory", c.keep_trajectory);
  top.known.emplace_back("fusion");
  if (const toml::node* fusion = slam.get("fusion"); fusion != nullptr && top.status.ok()) {
    const auto v = fusion->value_exact<std::string>();
    if (v && *v == "centroid") {
      c.fusion = FusionMode::kCentroidShift;
    } else if (v && *v == "covariance") {
      c.fusion = FusionMode::kCovarianceWeighted;
    } else {
      return Error{fmt::format("{}: slam.fusion must be \"centroid\" or \"covariance\"", source)};
    }
  }
  top.RejectUnknown({"motion", "matcher", "laser"});
  if (!top.status.ok()) return top.status;

  Binder motion{SubTable(slam, "motion"), "slam.motion.", source};
  motion.Bind("srr", c.motion.srr);
  motion.Bind("srt", c.motion.srt);
  motion.Bind("str", c.motion.str);
  motion.Bind("stt", c.motion.stt);
  motion.RejectUnknown({});
  if (!motion.status.ok()) return motion.status;

  MatcherConfig& m = c.matcher;
  Binder matcher{SubTable(slam, "matcher"), "slam.matcher.", source};
  matcher.Bind("sigma", m.sigma);
  matcher.Bind("kernel_size", m.kernel_size);
  matcher.Bind("lstep_m", m.lstep_m);
  matcher.Bind("astep_rad", m.astep_rad);
  matcher.Bind("iterations", m.iterations);
  matcher.Bind("lsigma", m.lsigma);
  matcher.Bind("lskip", m.lskip);
  matcher.Bind("minimum_score", m.minimum_score);
  matcher.Bind("beam_step", m.beam_step);
  matcher.Bind("free_cell_ratio", m.free_cell_ratio);
  matcher.Bind("free_cell_check", m.free_cell_check);
  matcher.Bind("compute_hessian", m.compute_hessian);
  matcher.Bind("hessian_step_m", m.hessian_step_m);
  matcher.Bind("hessian_step_rad", m.hessian_step_rad);
  matcher.RejectUnknown({});
  if (!matcher.status.ok()) return matcher.status;

  Binder laser{SubTable(slam, "laser"), "slam.laser.", source};
  laser.Bind("mount_x_m", c.laser_mount.x_m);
  laser.Bind("mount_y_m", c.laser_mount.y_m);
  laser.Bind("mount_yaw_rad", c.laser_mount.yaw_rad);
  laser.RejectUnknown({});
  if (!laser.status.ok()) return laser.status;

  if (Status s = ValidateFilterConfig(c); !s.ok()) {
    return Error{fmt::format("{}: slam.{}", source, s.error().message)};
  }
  config = c;
  return Status::Ok();
}

Status LoadFilterConfigFile(const std::string& path, FilterConfig& config) {
  std::ifstream in(path);
  if (!in) return Error{fmt::format("{}: cannot open", path)};
  std::stringstream text;
  text << in.rdbuf();
  return ApplyFilterConfigToml(text.str(), path, config);
}

}  // namespace doa::slam
