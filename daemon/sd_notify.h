// systemd's readiness/watchdog notification, written against the documented datagram protocol
// (sd_notify(3), "NOTIFY_SOCKET"): newline-separated KEY=VALUE assignments in one datagram to
// the AF_UNIX socket named by $NOTIFY_SOCKET ('@' = abstract namespace). No libsystemd needed.
// Without $NOTIFY_SOCKET (not started by systemd) every call is a successful no-op.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "common/result.h"

namespace doa::daemon {

class SystemdNotifier {
 public:
  // Reads $NOTIFY_SOCKET, $WATCHDOG_USEC and $WATCHDOG_PID once.
  static SystemdNotifier FromEnvironment();
  // For tests: an explicit socket path ("" = disabled) and watchdog interval (0 = none).
  SystemdNotifier(std::string socket_path, std::int64_t watchdog_interval_us);
  ~SystemdNotifier();
  SystemdNotifier(SystemdNotifier&& other) noexcept;
  SystemdNotifier& operator=(SystemdNotifier&&) = delete;
  SystemdNotifier(const SystemdNotifier&) = delete;
  SystemdNotifier& operator=(const SystemdNotifier&) = delete;

  bool enabled() const { return !socket_path_.empty(); }
  // WatchdogSec of the unit in µs, or 0 when the watchdog is off (or meant for another pid).
  std::int64_t watchdog_interval_us() const { return watchdog_interval_us_; }

  Status Ready(std::string_view status_text);
  Status SetStatus(std::string_view status_text);
  Status Watchdog();
  Status Stopping(std::string_view status_text);
  // Sends the raw assignments (e.g. "READY=1\nSTATUS=up").
  Status Send(std::string_view assignments);

 private:
  std::string socket_path_;
  std::int64_t watchdog_interval_us_ = 0;
  int fd_ = -1;
};

// "STATUS=" values must be one line: newlines would start a new assignment.
std::string OneLine(std::string_view text);

}  // namespace doa::daemon
