// The filter settings the robot runs: the operating point the shipped agent is trained at, is
// evaluated at and that the daemon uses (issue 22). They live in one file,
// config/doa-slamd.toml ([slam] tables), which every tool reads by default — doa-train,
// doa-agent-eval, doa-offline, tools/report, make demo, the board budgets; this function states
// the same values in code as the daemon's defaults, and tests hold the file, this function and
// the shipped weights' training record together (tests/daemon/config_test.cc,
// tests/nn/operating_point_test.cc). FilterConfig{} itself stays slam_gmapping's defaults.
#pragma once

#include <string>

#include "common/result.h"
#include "slam/filter_config.h"

namespace doa::slam {

FilterConfig OperatingPoint();

// config/doa-slamd.toml of the source tree the build was configured from.
std::string ShippedConfigPath();

// FilterConfig{} with the [slam] tables of `path` applied (the file's other tables are ignored).
Result<FilterConfig> LoadOperatingPoint(const std::string& path);

}  // namespace doa::slam
