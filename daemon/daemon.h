// doa-slamd as a library: what main() runs, and what the integration tests run in-process or in
// a forked child. Start-up (inputs, filter, degeneracy source, socket, threads, real-time
// set-up), the I/O thread's loop (pose stream, status, watchdog, map saves, control socket),
// and the bounded shutdown (stop the threads, save map and trajectory, exit 0).
#pragma once

#include <string>

#include "daemon/config.h"
#include "daemon/inputs.h"

namespace doa::daemon {

struct RunOptions {
  DaemonConfig config;
  bool config_from_file = false;  // false: built-in defaults (a replay's meta.txt then also
                                  // supplies the filter's update thresholds)
  ReplayOptions replay;
  std::string out_dir;      // overrides output.state_dir ("--out")
  std::string socket_path;  // overrides output.socket_path ("--socket")
  bool realtime = true;     // apply [realtime] (off for replays: not real-time critical)
};

// Exit codes: 0 after SIGTERM/SIGINT or when the inputs ended (everything saved); 1 when
// start-up failed (bad input device, weights, directories) or saving at exit failed; 2 when
// the shutdown bound was exceeded.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitShutdownTimeout = 2;

int RunDaemon(const RunOptions& options);

}  // namespace doa::daemon
