#include "tools/offline/offline_options.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string_view>

#include "nn/factor_source/network_source.h"
#include "slam/filter_config_toml.h"
#include "slam/fusion.h"
#include "slam/operating_point.h"
#include "tools/offline/replay_folder_reader.h"

namespace doa::offline {

std::string Usage() {
  return R"(usage: doa-offline --log FILE|DIR --out DIR [options]
  --log FILE|DIR        CARMEN log (.clf or .clf.gz), or a replay folder (read through the drivers)
  --out DIR             writes trajectory.tum, factor.csv, map.pgm, map.yaml, map.png
  --config FILE         TOML file with [slam] settings (slam/README.md); flags override it
                        (default: the robot's operating point, config/doa-slamd.toml)
  --particles N         number of particles (default 30)
  --seed S              random seed (default 42)
  --doa NAME            degeneracy source: off|constant|hessian|oracle|network (default off)
  --labels FILE         labels.csv for --doa oracle (default: DIR/labels.csv of a replay folder)
  --weights FILE        weights file for --doa network
  --engine float|fixed  inference engine of --doa network (default float)
  --hessian-threshold X threshold of the hessian rule (default 0.7)
  --oracle-factor X     a applied by the oracle on degenerate labels (default 0.9)
  --constant-factor X   a of --doa constant, on every update (default 1)
  --fusion MODE         centroid (eq. 12) | covariance (covariance-weighted form) | directional
  --linear-update M     linear travel between updates, m (default 1.0)
  --angular-update RAD  angular travel between updates, rad (default 0.5)
  --temporal-update S   also update after S seconds (default -1: off)
  --max-range M         sensor range limit, m (default: scan max - 0.01)
  --max-urange M        range used for mapping and matching, m (default: max range)
  --no-return-clears B  true: no-return beams clear free space up to the usable range
  --workers N           extra threads for per-particle matching (default 0)
  --max-scans N         stop after N scans
  --no-map              do not write the map files
  --cloud-stats         also write clouds.csv: size and shape of every update's particle clouds
  --trace-updates       also write updates.csv: per update and particle p_u, p_z, kept pose, weight
  --quiet               no progress display
)";
}

namespace {

Status ParseDouble(std::string_view flag, std::string_view text, double& out) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  if (ec != std::errc() || ptr != end || !std::isfinite(out)) {
    return Error{fmt::format("{}: not a number: '{}'", flag, text)};
  }
  return Status::Ok();
}

template <class T>
Status ParseInteger(std::string_view flag, std::string_view text, T& out) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  if (ec != std::errc() || ptr != end) {
    return Error{fmt::format("{}: not a non-negative integer: '{}'", flag, text)};
  }
  return Status::Ok();
}

}  // namespace

Result<Options> ParseOptions(int argc, char** argv) {
  Options o;
  std::vector<std::string_view> args(argv + 1, argv + argc);
  // The config file first, so that flags override it; without --config, the robot's operating
  // point (config/doa-slamd.toml, slam/operating_point.h).
  bool config_given = false;
  for (const std::string_view a : args) config_given = config_given || a == "--config";
  if (!config_given) {
    if (Status s = slam::LoadFilterConfigFile(slam::ShippedConfigPath(), o.filter); !s.ok()) {
      return s.error();
    }
  }
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--config") {
      if (i + 1 >= args.size()) return Error{"--config needs a value"};
      if (Status s = slam::LoadFilterConfigFile(std::string(args[i + 1]), o.filter); !s.ok()) {
        return s.error();
      }
    }
  }
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view flag = args[i];
    if (flag == "--help" || flag == "-h") {
      o.help = true;
      return o;
    }
    if (flag == "--no-map") {
      o.no_map = true;
      continue;
    }
    if (flag == "--cloud-stats") {
      o.cloud_stats = true;
      continue;
    }
    if (flag == "--trace-updates") {
      o.trace_updates = true;
      continue;
    }
    if (flag == "--quiet") {
      o.quiet = true;
      continue;
    }
    if (i + 1 >= args.size()) return Error{fmt::format("{} needs a value (or is unknown)", flag)};
    const std::string_view v = args[++i];
    Status s = Status::Ok();
    int integer = 0;
    if (flag == "--log") {
      o.log_path = v;
    } else if (flag == "--out") {
      o.out_dir = v;
    } else if (flag == "--config") {
      // applied above
    } else if (flag == "--particles") {
      s = ParseInteger(flag, v, o.filter.particles);
    } else if (flag == "--seed") {
      s = ParseInteger(flag, v, o.seed);
    } else if (flag == "--doa") {
      o.doa = v;
    } else if (flag == "--labels") {
      o.labels_path = v;
    } else if (flag == "--weights") {
      o.source_options.weights_path = v;
    } else if (flag == "--engine") {
      if (v != "float" && v != "fixed") {
        s = Error{fmt::format("--engine: expected float or fixed, got '{}'", v)};
      }
      o.engine = v;
    } else if (flag == "--hessian-threshold") {
      s = ParseDouble(flag, v, o.source_options.hessian_threshold);
    } else if (flag == "--oracle-factor") {
      s = ParseDouble(flag, v, o.source_options.oracle_factor);
    } else if (flag == "--constant-factor") {
      s = ParseDouble(flag, v, o.source_options.constant_factor);
    } else if (flag == "--fusion") {
      if (const std::optional<slam::FusionMode> mode = slam::ParseFusionMode(v)) {
        o.filter.fusion = *mode;
      } else {
        s = Error{
            fmt::format("--fusion: expected centroid, covariance or directional, got '{}'", v)};
      }
    } else if (flag == "--linear-update") {
      s = ParseDouble(flag, v, o.filter.linear_update_m);
    } else if (flag == "--angular-update") {
      s = ParseDouble(flag, v, o.filter.angular_update_rad);
    } else if (flag == "--temporal-update") {
      s = ParseDouble(flag, v, o.filter.temporal_update_s);
    } else if (flag == "--max-range") {
      s = ParseDouble(flag, v, o.filter.max_range_m);
    } else if (flag == "--no-return-clears") {
      if (v == "true" || v == "false") {
        o.filter.no_return_clears = v == "true";
      } else {
        s = Error{fmt::format("--no-return-clears: expected true or false, got '{}'", v)};
      }
    } else if (flag == "--max-urange") {
      s = ParseDouble(flag, v, o.filter.max_urange_m);
    } else if (flag == "--workers") {
      s = ParseInteger(flag, v, o.filter.worker_threads);
    } else if (flag == "--max-scans") {
      s = ParseInteger(flag, v, o.max_scans);
    } else {
      return Error{fmt::format("unknown option {}", flag)};
    }
    (void)integer;
    if (!s.ok()) return s.error();
  }
  if (o.log_path.empty()) return Error{"--log is required"};
  if (o.out_dir.empty()) return Error{"--out is required"};
  std::error_code ec;
  if (std::filesystem::is_directory(o.log_path, ec)) {
    // A replay folder (docs/replay-format.md) is read through the drivers
    // (replay_folder_reader.h); a folder with only log.clf falls back to its CARMEN export.
    const std::string folder = o.log_path;
    if (!IsReplayFolder(folder)) o.log_path = folder + "/log.clf";
    if (!IsReplayFolder(folder) && !std::filesystem::exists(o.log_path, ec)) {
      return Error{
          fmt::format("{}: a replay folder needs log.clf (docs/replay-format.md)", folder)};
    }
    if (o.labels_path.empty() && std::filesystem::exists(folder + "/labels.csv", ec)) {
      o.labels_path = folder + "/labels.csv";
    }
  }
  if (Status s = slam::ValidateFilterConfig(o.filter); !s.ok()) return s.error();
  // --doa network --engine fixed is the table's "network-fixed" entry (nn/factor_source).
  if (o.doa == "network" && o.engine == "fixed") o.doa = "network-fixed";
  if (o.doa.rfind("network", 0) == 0) {
    if (Status s = nn::CheckNetworkParticleCount(static_cast<std::size_t>(o.filter.particles));
        !s.ok())
      return s.error();
  }
  return o;
}

}  // namespace doa::offline
