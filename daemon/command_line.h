// doa-slamd's command line (`doa-slamd --help` prints the usage).
#pragma once

#include <string>

#include "common/result.h"
#include "daemon/daemon.h"

namespace doa::daemon {

inline constexpr const char* kDefaultConfigPath = "/etc/doa-slamd/doa-slamd.toml";

struct CommandLine {
  enum class Action { kRun, kCheckConfig, kHelp, kVersion };
  Action action = Action::kRun;
  std::string config_path;  // kRun (may be empty for a replay), kCheckConfig
  RunOptions run;           // kRun: the configuration already loaded and overridden
};

// Parses the flags and, for kRun, loads the configuration (the default path when --config is
// not given, except with --replay, which runs on the built-in defaults).
Result<CommandLine> ParseCommandLine(int argc, char** argv);
std::string Usage();

}  // namespace doa::daemon
