// doa-slamd's command line (`doa-slamd --help` prints the usage; help2man makes the manual page
// from it: daemon/debian/make-package-docs).
#pragma once

#include <optional>
#include <string>

#include "common/result.h"
#include "daemon/daemon.h"

namespace doa::daemon {

inline constexpr const char* kDefaultConfigPath = "/etc/doa-slamd/doa-slamd.toml";

struct CommandLine {
  enum class Action { kRun, kCheckConfig, kVersion };
  Action action = Action::kRun;
  std::string config_path;  // kRun (may be empty for a replay), kCheckConfig
  std::string log_level;    // --log-level: replaces [daemon] log_level when set
  RunOptions run;           // kRun: the flags; LoadRunConfig adds the configuration
};

// Parses the flags into `line`. Returns the exit code when doa-slamd must stop now: 0 after
// --help, 2 (common/command_line.h) on a usage error.
std::optional<int> ParseCommandLine(int argc, char** argv, CommandLine& line);

// For kRun: loads the configuration (the default path when --config is not given, except with
// --replay, which runs on the built-in defaults) and applies the flags that override it.
Status LoadRunConfig(CommandLine& line);

}  // namespace doa::daemon
