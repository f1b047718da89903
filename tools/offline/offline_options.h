// doa-offline's command line (common/command_line.h): flags, an optional TOML file
// (slam/filter_config_toml.h) and the table of degeneracy sources it can build by name.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/result.h"
#include "slam/degeneracy_source.h"
#include "slam/filter_config.h"

namespace doa::offline {

struct Options {
  std::string log_path;  // CARMEN log, or a replay folder (its log.clf)
  std::string out_dir;
  std::uint64_t seed = 42;
  std::string doa = "off";
  std::string engine = "float";  // --engine for --doa network: float | fixed (nn/factor_source)
  std::string labels_path;       // --labels: labels.csv for --doa oracle (read by LoadOracleLabels)
  slam::DegeneracySourceOptions source_options;
  slam::FilterConfig filter;
  std::size_t max_scans = 0;  // 0 = all
  bool no_map = false;
  bool cloud_stats = false;    // --cloud-stats: DIR/clouds.csv, slam/cloud_statistics.h per update
  bool trace_updates = false;  // --trace-updates: DIR/updates.csv, one row per particle per update
  bool quiet = false;
};

// Parses argv into `options`: the --config file (default: the robot's operating point,
// config/doa-slamd.toml) is applied first, then the flags, whatever their order. Returns the
// exit code when doa-offline must stop now: 0 after --help, 2 on a usage error (a bad flag, or
// a configuration or log the flags name that cannot be used).
std::optional<int> ParseOptions(int argc, char** argv, Options& options);

// Sources selectable with --doa: the built-in ones plus those other modules add in
// degeneracy_sources.cc (one line each).
std::vector<slam::DegeneracySourceEntry> DegeneracySources();

// --doa oracle: reads labels.csv (sim::ReadLabelsCsv) into source_options.oracle_labels; does
// nothing for another source or without a labels file (the oracle's factory then says so).
Status LoadOracleLabels(Options& options);

}  // namespace doa::offline
