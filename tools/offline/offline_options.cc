#include "tools/offline/offline_options.h"

#include <fmt/format.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/command_line.h"
#include "nn/factor_source/network_source.h"
#include "slam/filter_config_toml.h"
#include "slam/fusion.h"
#include "slam/operating_point.h"
#include "tools/offline/replay_folder_reader.h"

namespace doa::offline {
namespace {

// The flags that override one [slam] setting: applied once the configuration file is loaded.
class FilterFlags {
 public:
  explicit FilterFlags(CLI::App& app) : app_(app) {}

  template <class T>
  CLI::Option* Add(const std::string& name, T slam::FilterConfig::*field, const std::string& help) {
    auto value = std::make_shared<T>();
    CLI::Option* option = app_.add_option(name, *value, help);
    overrides_.push_back([option, value, field](slam::FilterConfig& filter) {
      if (option->count() > 0) filter.*field = *value;
    });
    return option;
  }
  // A flag whose text the caller turns into the setting.
  CLI::Option* AddText(const std::string& name, const std::string& help,
                       std::function<void(const std::string&, slam::FilterConfig&)> apply) {
    auto value = std::make_shared<std::string>();
    CLI::Option* option = app_.add_option(name, *value, help);
    overrides_.push_back([option, value, apply](slam::FilterConfig& filter) {
      if (option->count() > 0) apply(*value, filter);
    });
    return option;
  }

  void ApplyTo(slam::FilterConfig& filter) const {
    for (const auto& override_flag : overrides_) override_flag(filter);
  }

 private:
  CLI::App& app_;
  std::vector<std::function<void(slam::FilterConfig&)>> overrides_;
};

// A replay folder (docs/replay-format.md) is read through the drivers (replay_folder_reader.h);
// a folder with only log.clf falls back to its CARMEN export. Its labels.csv is the oracle's
// default.
Status ResolveLogFolder(Options& o) {
  std::error_code ec;
  if (!std::filesystem::is_directory(o.log_path, ec)) return Status::Ok();
  const std::string folder = o.log_path;
  if (!IsReplayFolder(folder)) o.log_path = folder + "/log.clf";
  if (!IsReplayFolder(folder) && !std::filesystem::exists(o.log_path, ec)) {
    return Error{fmt::format("{}: a replay folder needs log.clf (docs/replay-format.md)", folder)};
  }
  if (o.labels_path.empty() && std::filesystem::exists(folder + "/labels.csv", ec)) {
    o.labels_path = folder + "/labels.csv";
  }
  return Status::Ok();
}

}  // namespace

std::optional<int> ParseOptions(int argc, char** argv, Options& o) {
  CLI::App app{
      "Runs the particle filter over a recorded log (CARMEN .clf/.clf.gz, a replay "
      "folder read through the drivers, or a recording FILE.mcap) and writes "
      "trajectory.tum, factor.csv and map.pgm/.yaml/.png (slam/README.md). The last "
      "line is the machine-readable summary.",
      "doa-offline"};
  app.add_option("--log", o.log_path,
                 "CARMEN log (.clf or .clf.gz), a replay folder (read through the drivers) or a "
                 "recording (.mcap)")
      ->required()
      ->type_name("FILE|DIR");
  app.add_option("--out", o.out_dir,
                 "writes trajectory.tum, factor.csv, map.pgm, map.yaml, map.png")
      ->required()
      ->type_name("DIR");
  std::vector<std::string> config_paths;  // each applied in turn (a second one adds to the first)
  app.add_option("--config", config_paths,
                 "TOML file with [slam] settings (slam/README.md); flags override it (default: "
                 "the robot's operating point, config/doa-slamd.toml)")
      ->allow_extra_args(false)
      ->type_name("FILE");
  FilterFlags filter(app);
  filter.Add("--particles", &slam::FilterConfig::particles, "number of particles (default 30)");
  app.add_option("--seed", o.seed, "random seed")->capture_default_str();
  app.add_option("--doa", o.doa, "degeneracy source: off|constant|hessian|oracle|network")
      ->capture_default_str();
  app.add_option("--labels", o.labels_path,
                 "labels.csv for --doa oracle (default: DIR/labels.csv of a replay folder)");
  app.add_option("--weights", o.source_options.weights_path, "weights file for --doa network");
  app.add_option("--engine", o.engine, "inference engine of --doa network")
      ->capture_default_str()
      ->check(CLI::IsMember({"float", "fixed"}));
  app.add_option("--hessian-threshold", o.source_options.hessian_threshold,
                 "threshold of the hessian rule")
      ->capture_default_str();
  app.add_option("--oracle-factor", o.source_options.oracle_factor,
                 "a applied by the oracle on degenerate labels")
      ->capture_default_str();
  app.add_option("--constant-factor", o.source_options.constant_factor,
                 "a of --doa constant, on every update")
      ->capture_default_str();
  filter
      .AddText("--fusion",
               "centroid (eq. 12) | covariance (covariance-weighted form) | directional",
               [](const std::string& text, slam::FilterConfig& c) {
                 c.fusion = *slam::ParseFusionMode(text);
               })
      ->check(CLI::IsMember({"centroid", "covariance", "directional"}));
  filter.Add("--linear-update", &slam::FilterConfig::linear_update_m,
             "linear travel between updates, m (default 1.0)");
  filter.Add("--angular-update", &slam::FilterConfig::angular_update_rad,
             "angular travel between updates, rad (default 0.5)");
  filter.Add("--temporal-update", &slam::FilterConfig::temporal_update_s,
             "also update after S seconds (default -1: off)");
  filter.Add("--max-range", &slam::FilterConfig::max_range_m,
             "sensor range limit, m (default: scan max - 0.01)");
  filter.Add("--max-urange", &slam::FilterConfig::max_urange_m,
             "range used for mapping and matching, m (default: max range)");
  filter
      .AddText("--no-return-clears",
               "true: no-return beams clear free space up to the usable range",
               [](const std::string& text, slam::FilterConfig& c) {
                 c.no_return_clears = text == "true";
               })
      ->check(CLI::IsMember({"true", "false"}));
  filter.Add("--workers", &slam::FilterConfig::worker_threads,
             "extra threads for per-particle matching (default 0)");
  app.add_option("--max-scans", o.max_scans, "stop after N scans (default: all)");
  app.add_flag("--no-map", o.no_map, "do not write the map files");
  app.add_flag("--cloud-stats", o.cloud_stats,
               "also write clouds.csv: size and shape of every update's particle clouds");
  app.add_flag("--trace-updates", o.trace_updates,
               "also write updates.csv: per update and particle p_u, p_z, kept pose, weight");
  app.add_flag("--quiet", o.quiet, "no progress display");
  if (std::optional<int> code = cli::Parse(app, argc, argv)) return code;

  // The configuration first, so that the flags override it.
  if (config_paths.empty()) config_paths.push_back(slam::ShippedConfigPath());
  for (const std::string& path : config_paths) {
    if (Status s = slam::LoadFilterConfigFile(path, o.filter); !s.ok()) {
      return cli::UsageError(app, s.error().message);
    }
  }
  filter.ApplyTo(o.filter);
  if (Status s = ResolveLogFolder(o); !s.ok()) return cli::UsageError(app, s.error().message);
  if (Status s = slam::ValidateFilterConfig(o.filter); !s.ok()) {
    return cli::UsageError(app, s.error().message);
  }
  // --doa network --engine fixed is the table's "network-fixed" entry (nn/factor_source).
  if (o.doa == "network" && o.engine == "fixed") o.doa = "network-fixed";
  if (o.doa.rfind("network", 0) == 0) {
    if (Status s = nn::CheckNetworkParticleCount(static_cast<std::size_t>(o.filter.particles));
        !s.ok()) {
      return cli::UsageError(app, s.error().message);
    }
  }
  return std::nullopt;
}

}  // namespace doa::offline
