#include "slam/filter_config_toml.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <fstream>
#include <optional>
#include <sstream>

#include "slam/fusion.h"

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

// A TOML float: the shortest text that reads back to the same double, always with a decimal
// point or exponent (so that "1" stays a float key's value, not an integer).
std::string Float(double v) {
  std::string text = fmt::format("{}", v);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
  return text;
}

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
  top.Bind("linear_update_m", c.linear_update_m);
  top.Bind("angular_update_rad", c.angular_update_rad);
  top.Bind("temporal_update_s", c.temporal_update_s);
  top.Bind("resample_threshold", c.resample_threshold);
  top.Bind("ogain", c.ogain);
  top.Bind("fusion_covariance_floor_m2", c.fusion_covariance_floor_m2);
  top.Bind("fusion_score_tolerance", c.fusion_score_tolerance);
  top.Bind("fusion_factor_deadband", c.fusion_factor_deadband);
  top.Bind("temper_likelihood", c.temper_likelihood);
  top.Bind("worker_threads", c.worker_threads);
  top.Bind("keep_trajectory", c.keep_trajectory);
  top.known.emplace_back("fusion");
  if (const toml::node* fusion = slam.get("fusion"); fusion != nullptr && top.status.ok()) {
    const auto v = fusion->value_exact<std::string>();
    const std::optional<FusionMode> mode = v ? ParseFusionMode(*v) : std::nullopt;
    if (!mode) {
      return Error{fmt::format(
          "{}: slam.fusion must be \"centroid\", \"covariance\" or \"directional\"", source)};
    }
    c.fusion = *mode;
  }
  top.RejectUnknown({"motion", "matcher", "laser", "beams"});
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
  matcher.Bind("free_cell_ratio", m.free_cell_ratio);
  matcher.Bind("free_cell_check", m.free_cell_check);
  matcher.Bind("compute_hessian", m.compute_hessian);
  matcher.Bind("hessian_step_m", m.hessian_step_m);
  matcher.Bind("hessian_step_rad", m.hessian_step_rad);
  matcher.RejectUnknown({});
  if (!matcher.status.ok()) return matcher.status;

  Binder beams{SubTable(slam, "beams"), "slam.beams.", source};
  beams.Bind("one_per_cell_m", c.beams.one_per_cell_m);
  beams.Bind("match_beams", c.beams.match_beams);
  beams.Bind("coarse_stride", c.beams.coarse_stride);
  beams.Bind("coarse_refinements", c.beams.coarse_refinements);
  beams.Bind("likelihood_on_match_beams", c.beams.likelihood_on_match_beams);
  beams.Bind("thin_rays", c.beams.thin_rays);
  beams.RejectUnknown({});
  if (!beams.status.ok()) return beams.status;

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

std::string FormatFilterConfigToml(const FilterConfig& c) {
  const MatcherConfig& m = c.matcher;
  const BeamSelectionConfig& b = c.beams;
  // {} of fmt prints the shortest representation that reads back to the same double.
  return fmt::format(
      "[slam]\nparticles = {}\ndelta_m = {}\nmax_range_m = {}\nmax_urange_m = {}\n"
      "no_return_clears = {}\nlinear_update_m = {}\nangular_update_rad = {}\n"
      "temporal_update_s = {}\nresample_threshold = {}\nogain = {}\nfusion = \"{}\"\n"
      "fusion_covariance_floor_m2 = {}\nfusion_score_tolerance = {}\nfusion_factor_deadband = {}\n"
      "temper_likelihood = {}\n"
      "worker_threads = {}\nkeep_trajectory = {}\n"
      "\n[slam.motion]\nsrr = {}\nsrt = {}\nstr = {}\nstt = {}\n"
      "\n[slam.matcher]\nsigma = {}\nkernel_size = {}\nlstep_m = {}\nastep_rad = {}\n"
      "iterations = {}\nlsigma = {}\nlskip = {}\nminimum_score = {}\nfree_cell_ratio = {}\n"
      "free_cell_check = {}\ncompute_hessian = {}\nhessian_step_m = {}\nhessian_step_rad = {}\n"
      "\n[slam.beams]\none_per_cell_m = {}\nmatch_beams = {}\ncoarse_stride = {}\n"
      "coarse_refinements = {}\nlikelihood_on_match_beams = {}\nthin_rays = {}\n"
      "\n[slam.laser]\nmount_x_m = {}\nmount_y_m = {}\nmount_yaw_rad = {}\n",
      c.particles, Float(c.delta_m), Float(c.max_range_m), Float(c.max_urange_m),
      c.no_return_clears, Float(c.linear_update_m), Float(c.angular_update_rad),
      Float(c.temporal_update_s), Float(c.resample_threshold), Float(c.ogain),
      FusionModeName(c.fusion), Float(c.fusion_covariance_floor_m2),
      Float(c.fusion_score_tolerance), Float(c.fusion_factor_deadband), c.temper_likelihood,
      c.worker_threads, c.keep_trajectory, Float(c.motion.srr), Float(c.motion.srt),
      Float(c.motion.str), Float(c.motion.stt), Float(m.sigma), m.kernel_size, Float(m.lstep_m),
      Float(m.astep_rad), m.iterations, Float(m.lsigma), m.lskip, Float(m.minimum_score),
      Float(m.free_cell_ratio), m.free_cell_check, m.compute_hessian, Float(m.hessian_step_m),
      Float(m.hessian_step_rad), Float(b.one_per_cell_m), b.match_beams, b.coarse_stride,
      b.coarse_refinements, b.likelihood_on_match_beams, b.thin_rays, Float(c.laser_mount.x_m),
      Float(c.laser_mount.y_m), Float(c.laser_mount.yaw_rad));
}

Status LoadFilterConfigFile(const std::string& path, FilterConfig& config) {
  std::ifstream in(path);
  if (!in) return Error{fmt::format("{}: cannot open", path)};
  std::stringstream text;
  text << in.rdbuf();
  return ApplyFilterConfigToml(text.str(), path, config);
}

}  // namespace doa::slam
