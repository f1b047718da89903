// Header-only helpers shared by the fd-based sources of both drivers (m10p and can_odom): an
// eventfd that RequestShutdown() signals (async-signal-safe), and a poll on a device fd plus
// that eventfd with EINTR handled against a monotonic deadline.
#pragma once

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>

#include "common/monotonic_clock.h"

namespace doa::io {

class WakeupEvent {
 public:
  WakeupEvent() : fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {}
  ~WakeupEvent() {
    if (fd_ >= 0) ::close(fd_);
  }
  WakeupEvent(const WakeupEvent&) = delete;
  WakeupEvent& operator=(const WakeupEvent&) = delete;

  bool ok() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  // Async-signal-safe: a lock-free atomic store and a write(2).
  void Signal() {
    signalled_.store(true, std::memory_order_release);
    if (fd_ >= 0) {
      const std::uint64_t one = 1;
      [[maybe_unused]] const ssize_t n = ::write(fd_, &one, sizeof one);
    }
  }
  bool signalled() const { return signalled_.load(std::memory_order_acquire); }

 private:
  int fd_;
  std::atomic<bool> signalled_{false};
  static_assert(std::atomic<bool>::is_always_lock_free);
};

enum class WaitResult : std::uint8_t { kReady, kTimeout, kWoken, kHangup, kError };

struct WaitOutcome {
  WaitResult result = WaitResult::kTimeout;
  int error = 0;  // errno for kError
  // kReady with POLLHUP/POLLERR/POLLNVAL beside the data: a tty whose device went away reports
  // readable (its read returns 0) together with the hang-up.
  bool hangup = false;
};

// Waits until `fd` has `events` (POLLIN / POLLOUT), the wakeup fires, or `timeout` passes.
// fd < 0 waits on the wakeup alone. kHangup: POLLHUP/POLLERR/POLLNVAL without data ready.
inline WaitOutcome WaitForFd(int fd, short events, const WakeupEvent& wakeup,
                             std::chrono::milliseconds timeout) {
  const std::int64_t deadline_ns = MonotonicNowNs() + timeout.count() * 1'000'000;
  while (true) {
    if (wakeup.signalled()) return {WaitResult::kWoken, 0};
    pollfd fds[2] = {{wakeup.fd(), POLLIN, 0}, {fd, events, 0}};
    const std::int64_t remaining_ns = deadline_ns - MonotonicNowNs();
    // Round up so a sub-millisecond remainder still waits instead of spinning.
    const int wait_ms =
        remaining_ns <= 0 ? 0 : static_cast<int>((remaining_ns + 999'999) / 1'000'000);
    const int n = ::poll(fds, fd >= 0 ? 2 : 1, wait_ms);
    if (n < 0) {
      if (errno == EINTR) continue;
      return {WaitResult::kError, errno};
    }
    if (fds[0].revents != 0 || wakeup.signalled()) return {WaitResult::kWoken, 0};
    if (n == 0) {
      if (MonotonicNowNs() >= deadline_ns) return {WaitResult::kTimeout, 0};
      continue;
    }
    const bool hangup = (fds[1].revents & (POLLHUP | POLLERR | POLLNVAL)) != 0;
    if ((fds[1].revents & events) != 0) return {WaitResult::kReady, 0, hangup};
    if (hangup) return {WaitResult::kHangup, 0};
  }
}

}  // namespace doa::io
