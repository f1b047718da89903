// doa-slamd: see daemon/README.md and `doa-slamd --help`.
#include <cstdio>

#include "daemon/command_line.h"
#include "daemon/config.h"
#include "daemon/daemon.h"

int main(int argc, char** argv) {
  using doa::daemon::CommandLine;
  CommandLine line;
  if (std::optional<int> code = doa::daemon::ParseCommandLine(argc, argv, line)) return *code;
  switch (line.action) {
    case CommandLine::Action::kVersion:
      std::printf("doa-slamd %s\n", DOA_VERSION);
      return 0;
    case CommandLine::Action::kCheckConfig: {
      auto config = doa::daemon::LoadConfig(line.config_path);
      if (!config.ok()) {
        std::fprintf(stderr, "%s\n", config.error().message.c_str());
        return doa::daemon::kExitFailure;
      }
      std::printf("%s: ok\n", line.config_path.c_str());
      return 0;
    }
    case CommandLine::Action::kRun:
      break;
  }
  if (doa::Status s = doa::daemon::LoadRunConfig(line); !s.ok()) {
    std::fprintf(stderr, "doa-slamd: %s\n", s.error().message.c_str());
    return doa::daemon::kExitFailure;
  }
  return doa::daemon::RunDaemon(line.run);
}
