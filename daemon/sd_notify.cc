#include "daemon/sd_notify.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace doa::daemon {

SystemdNotifier SystemdNotifier::FromEnvironment() {
  const char* socket_path = std::getenv("NOTIFY_SOCKET");
  std::int64_t watchdog_us = 0;
  if (const char* usec = std::getenv("WATCHDOG_USEC")) {
    char* end = nullptr;
    const long long value = std::strtoll(usec, &end, 10);
    if (end != usec && *end == '\0' && value > 0) watchdog_us = value;
    // WATCHDOG_PID names the process the watchdog is meant for; a child of ours must not ping.
    if (const char* pid = std::getenv("WATCHDOG_PID")) {
      if (std::strtoll(pid, nullptr, 10) != static_cast<long long>(::getpid())) watchdog_us = 0;
    }
  }
  return SystemdNotifier(socket_path != nullptr ? socket_path : "", watchdog_us);
}

SystemdNotifier::SystemdNotifier(std::string socket_path, std::int64_t watchdog_interval_us)
    : socket_path_(std::move(socket_path)), watchdog_interval_us_(watchdog_interval_us) {
  if (socket_path_.size() >= sizeof(sockaddr_un::sun_path)) socket_path_.clear();
  if (!socket_path_.empty() && socket_path_[0] != '/' && socket_path_[0] != '@') {
    socket_path_.clear();  // vsock and other schemes are not used on the robot
  }
}

SystemdNotifier::SystemdNotifier(SystemdNotifier&& other) noexcept
    : socket_path_(std::move(other.socket_path_)),
      watchdog_interval_us_(other.watchdog_interval_us_),
      fd_(other.fd_) {
  other.fd_ = -1;
  other.socket_path_.clear();
}

SystemdNotifier::~SystemdNotifier() {
  if (fd_ >= 0) ::close(fd_);
}

Status SystemdNotifier::Send(std::string_view assignments) {
  if (!enabled()) return Status::Ok();
  if (fd_ < 0) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) return Error{std::string("sd_notify: socket: ") + std::strerror(errno)};
  }
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, socket_path_.data(), socket_path_.size());
  if (address.sun_path[0] == '@') address.sun_path[0] = '\0';  // abstract namespace
  // The address length counts the name only: abstract names are not NUL-terminated.
  const auto length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + socket_path_.size());
  const ssize_t sent = ::sendto(fd_, assignments.data(), assignments.size(), MSG_NOSIGNAL,
                                reinterpret_cast<const sockaddr*>(&address), length);
  if (sent < 0) {
    return Error{"sd_notify to " + socket_path_ + ": " + std::strerror(errno)};
  }
  return Status::Ok();
}

Status SystemdNotifier::Ready(std::string_view status_text) {
  return Send("READY=1\nSTATUS=" + OneLine(status_text));
}

Status SystemdNotifier::SetStatus(std::string_view status_text) {
  return Send("STATUS=" + OneLine(status_text));
}

Status SystemdNotifier::Watchdog() {
  if (watchdog_interval_us_ == 0) return Status::Ok();
  return Send("WATCHDOG=1");
}

Status SystemdNotifier::Stopping(std::string_view status_text) {
  return Send("STOPPING=1\nSTATUS=" + OneLine(status_text));
}

std::string OneLine(std::string_view text) {
  std::string line(text);
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return line;
}

}  // namespace doa::daemon
