// Runs doa-slamd (the library's RunDaemon, what main() calls) in a forked child, as the tests
// need a real process for signals, exit codes and SIGKILL, and talks to it over its socket.
// fork() without exec also works under qemu-aarch64's user mode, where the cross-built tests run.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>

#include "common/result.h"
#include "common/tum_trajectory.h"
#include "daemon/daemon.h"

namespace doa::daemon::testing {

// A small, fast filter for tests: few particles, decimated beams, updates every 0.2 m / 0.2 rad,
// DOA off (8 particles; the network needs 30).
DaemonConfig SmallTestConfig();
// The same with DOA on: 30 particles (the network's input) and the shipped agent
// (`[doa] source = "network"`, nn/models/doa-agent.doaw of this checkout).
DaemonConfig DoaOnTestConfig();

// `close_in_child`: descriptors of the test the daemon must not keep open (a pty master).
pid_t ForkDaemon(const RunOptions& options, std::initializer_list<int> close_in_child = {});
// The child's exit code, or nullopt when it did not exit within the timeout (it is then
// killed) or died of a signal (`signal_out` gets it).
std::optional<int> WaitForExit(pid_t pid, std::chrono::milliseconds timeout,
                               int* signal_out = nullptr);
// Connects until the daemon's socket answers `status` (true) or the time is up.
bool WaitForSocket(const std::string& socket_path, std::chrono::milliseconds timeout);
// The fields of one `status` reply, empty on failure.
std::map<std::string, std::string, std::less<>> QueryStatus(const std::string& socket_path);
std::string QueryPose(const std::string& socket_path);

// Sleeps until CLOCK_MONOTONIC reaches `deadline_ns`.
void SleepUntil(std::int64_t deadline_ns);

// The whole file as text ("" when it cannot be read: the caller's expectations then fail).
std::string ReadText(const std::string& path);
// The file's last line: for status.log, the daemon's final account of the run.
std::string LastLine(const std::string& path);

// Reads a TUM trajectory, failing the calling test on error.
Trajectory ReadTrajectory(const std::string& path);

}  // namespace doa::daemon::testing
