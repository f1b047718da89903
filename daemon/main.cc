// doa-slamd: see daemon/README.md and `doa-slamd --help`.
#include <cstdio>

#include "daemon/command_line.h"
#include "daemon/config.h"
#include "daemon/daemon.h"

int main(int argc, char** argv) {
  using doa::daemon::CommandLine;
  auto line = doa::daemon::ParseCommandLine(argc, argv);
  if (!line.ok()) {
    std::fprintf(stderr, "doa-slamd: %s\n(doa-slamd --help lists the options)\n",
                 line.error().message.c_str());
    return doa::daemon::kExitFailure;
  }
  switch (line->action) {
    case CommandLine::Action::kHelp:
      std::fputs(doa::daemon::Usage().c_str(), stdout);
      return 0;
    case CommandLine::Action::kVersion:
      std::printf("doa-slamd %s\n", DOA_VERSION);
      return 0;
    case CommandLine::Action::kCheckConfig: {
      auto config = doa::daemon::LoadConfig(line->config_path);
      if (!config.ok()) {
        std::fprintf(stderr, "%s\n", config.error().message.c_str());
        return doa::daemon::kExitFailure;
      }
      std::printf("%s: ok\n", line->config_path.c_str());
      return 0;
    }
    case CommandLine::Action::kRun:
      break;
  }
  return doa::daemon::RunDaemon(line->run);
}
