#include "daemon/stop_signals.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <string>

namespace doa::daemon {
namespace {

std::atomic<int> g_signal{0};
std::atomic<bool> g_stop{false};
int g_pipe[2] = {-1, -1};
StopSignals g_instance;

static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free,
              "signal handlers may only touch lock-free atomics");

void Wake() {
  const int saved_errno = errno;
  const char byte = 1;
  // Non-blocking: a full pipe already means "wake up".
  [[maybe_unused]] const ssize_t n = ::write(g_pipe[1], &byte, 1);
  errno = saved_errno;
}

extern "C" void OnStopSignal(int signal_number) {
  int expected = 0;
  g_signal.compare_exchange_strong(expected, signal_number);
  g_stop.store(true);
  Wake();
}

}  // namespace

Result<StopSignals*> StopSignals::Install() {
  if (g_pipe[0] < 0 && ::pipe2(g_pipe, O_CLOEXEC | O_NONBLOCK) != 0) {
    return Error{std::string("cannot create the signal pipe: ") + std::strerror(errno)};
  }
  g_signal.store(0);
  g_stop.store(false);
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  for (int signal_number : {SIGTERM, SIGINT}) {
    if (::sigaction(signal_number, &action, nullptr) != 0) {
      return Error{std::string("sigaction: ") + std::strerror(errno)};
    }
  }
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  ::sigaction(SIGPIPE, &ignore, nullptr);
  return &g_instance;
}

void StopSignals::Uninstall() {
  struct sigaction restore {};
  restore.sa_handler = SIG_DFL;
  sigemptyset(&restore.sa_mask);
  for (int signal_number : {SIGTERM, SIGINT, SIGPIPE})
    ::sigaction(signal_number, &restore, nullptr);
  for (int& fd : g_pipe) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
}

bool StopSignals::stop_requested() const { return g_stop.load(std::memory_order_acquire); }
int StopSignals::signal_number() const { return g_signal.load(std::memory_order_acquire); }
int StopSignals::wake_fd() const { return g_pipe[0]; }

void StopSignals::DrainWakeFd() const {
  char buffer[64];
  while (::read(g_pipe[0], buffer, sizeof buffer) > 0) {
  }
}

void StopSignals::RequestStop() const {
  g_stop.store(true, std::memory_order_release);
  Wake();
}

}  // namespace doa::daemon
