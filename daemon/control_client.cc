#include "daemon/control_client.h"

#include <fmt/format.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/monotonic_clock.h"

namespace doa::daemon {

Result<ControlClient> ControlClient::Connect(const std::string& socket_path) {
  sockaddr_un address{};
  if (socket_path.empty() || socket_path.size() >= sizeof address.sun_path) {
    return Error{"socket path must be 1 to 107 bytes: \"" + socket_path + "\""};
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Error{fmt::format("socket: {}", std::strerror(errno))};
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, socket_path.c_str(), socket_path.size() + 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const Error error{fmt::format("cannot connect to {}: {} (is doa-slamd running?)", socket_path,
                                  std::strerror(errno))};
    ::close(fd);
    return error;
  }
  return ControlClient(fd);
}

ControlClient::ControlClient(ControlClient&& other) noexcept
    : fd_(other.fd_), buffer_(std::move(other.buffer_)) {
  other.fd_ = -1;
}

ControlClient::~ControlClient() {
  if (fd_ >= 0) ::close(fd_);
}

Status ControlClient::Send(std::string_view command_line) {
  std::string line(command_line);
  line.push_back('\n');
  std::size_t sent = 0;
  while (sent < line.size()) {
    const ssize_t n = ::send(fd_, line.data() + sent, line.size() - sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Error{fmt::format("send: {}", std::strerror(errno))};
    }
    sent += static_cast<std::size_t>(n);
  }
  return Status::Ok();
}

Result<std::string> ControlClient::ReadLine(int timeout_ms) {
  const std::int64_t deadline_ns = MonotonicNowNs() + std::int64_t{timeout_ms} * 1'000'000;
  while (true) {
    const std::size_t newline = buffer_.find('\n');
    if (newline != std::string::npos) {
      std::string line = buffer_.substr(0, newline);
      buffer_.erase(0, newline + 1);
      return line;
    }
    const std::int64_t left_ms = (deadline_ns - MonotonicNowNs()) / 1'000'000;
    if (left_ms <= 0) return Error{fmt::format("no reply within {} ms", timeout_ms)};
    pollfd fd{fd_, POLLIN, 0};
    const int ready = ::poll(&fd, 1, static_cast<int>(left_ms));
    if (ready < 0 && errno != EINTR) return Error{fmt::format("poll: {}", std::strerror(errno))};
    if (ready <= 0) continue;
    char chunk[4096];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    if (n == 0) return Error{"the daemon closed the connection"};
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return Error{fmt::format("recv: {}", std::strerror(errno))};
    }
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

Result<std::string> ControlClient::Request(std::string_view command_line, int timeout_ms) {
  if (Status status = Send(command_line); !status) return status.error();
  return ReadLine(timeout_ms);
}

}  // namespace doa::daemon
