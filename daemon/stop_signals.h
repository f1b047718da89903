// SIGTERM and SIGINT ask the daemon to save and exit; the handler only records the request
// (an atomic flag plus one byte into a self-pipe so the I/O thread's poll() wakes up) and does
// nothing else, as async-signal safety demands. SIGPIPE is ignored: a pose client that hangs up
// must not kill the daemon (sends use MSG_NOSIGNAL as well).
#pragma once

#include "common/result.h"

namespace doa::daemon {

class StopSignals {
 public:
  // Installs the handlers (process-wide; one instance at a time).
  static Result<StopSignals*> Install();
  // Restores the default dispositions and closes the pipe.
  static void Uninstall();

  bool stop_requested() const;
  int signal_number() const;  // the first signal received, 0 if none
  // Readable once a stop was requested; poll() it beside the sockets.
  int wake_fd() const;
  // Drains the pipe after poll() reported it readable.
  void DrainWakeFd() const;
  // For code paths that stop without a signal (end of a replay, a fatal input error).
  void RequestStop() const;
};

}  // namespace doa::daemon
