#include "daemon/control_server.h"

#include <fmt/format.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace doa::daemon {
namespace {

Error SystemError(std::string_view what, const std::string& path) {
  return Error{fmt::format("{} {}: {}", what, path, std::strerror(errno))};
}

constexpr std::string_view kHelp = "ok commands=pose,status,subscribe,save-map,help";

}  // namespace

Result<std::unique_ptr<ControlServer>> ControlServer::Listen(const std::string& path, unsigned mode,
                                                             std::size_t max_clients) {
  sockaddr_un address{};
  if (path.empty() || path.size() >= sizeof address.sun_path) {
    return Error{"control socket path must be 1 to 107 bytes: \"" + path + "\""};
  }
  // Replace a socket left by a killed predecessor, but never another kind of file.
  struct stat info {};
  if (::lstat(path.c_str(), &info) == 0) {
    if (!S_ISSOCK(info.st_mode)) {
      return Error{"control socket path exists and is not a socket: " + path};
    }
    ::unlink(path.c_str());
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return SystemError("cannot create the control socket", path);
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const Error error = SystemError("cannot bind the control socket", path);
    ::close(fd);
    return error;
  }
  if (::chmod(path.c_str(), static_cast<mode_t>(mode)) != 0 || ::listen(fd, 8) != 0) {
    const Error error = SystemError("cannot listen on the control socket", path);
    ::close(fd);
    ::unlink(path.c_str());
    return error;
  }
  return std::unique_ptr<ControlServer>(new ControlServer(fd, path, max_clients));
}

ControlServer::ControlServer(int listen_fd, std::string path, std::size_t max_clients)
    : listen_fd_(listen_fd), path_(std::move(path)), max_clients_(max_clients) {}

ControlServer::~ControlServer() {
  for (Client& client : clients_) ::close(client.fd);
  ::close(listen_fd_);
  ::unlink(path_.c_str());
}

bool ControlServer::Poll(int timeout_ms, int extra_fd, Handler& handler) {
  poll_fds_.clear();
  poll_fds_.push_back({listen_fd_, POLLIN, 0});
  poll_fds_.push_back({extra_fd, POLLIN, 0});
  for (const Client& client : clients_) {
    const short events = static_cast<short>(POLLIN | (client.output.empty() ? 0 : POLLOUT));
    poll_fds_.push_back({client.fd, events, 0});
  }
  const int ready = ::poll(poll_fds_.data(), poll_fds_.size(), timeout_ms);
  if (ready <= 0) return false;  // timeout, or EINTR (a signal: the caller looks at its flag)
  const bool extra_ready = extra_fd >= 0 && (poll_fds_[1].revents & POLLIN) != 0;
  // Clients first (their indices match poll_fds_ only before Accept/Close change the list).
  for (std::size_t i = 0; i < clients_.size(); ++i) {
    const short revents = poll_fds_[i + 2].revents;
    Client& client = clients_[i];
    if ((revents & (POLLIN | POLLHUP | POLLERR)) != 0) ReadFrom(client, handler);
    if (client.fd >= 0 && (revents & POLLOUT) != 0) Flush(client);
  }
  std::erase_if(clients_, [](const Client& client) { return client.fd < 0; });
  if ((poll_fds_[0].revents & POLLIN) != 0) Accept();
  return extra_ready;
}

void ControlServer::Accept() {
  while (true) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;  // EAGAIN: no more pending connections
    if (clients_.size() >= max_clients_) {
      const std::string line = "error too many clients\n";
      [[maybe_unused]] const ssize_t n = ::send(fd, line.data(), line.size(), MSG_NOSIGNAL);
      ::close(fd);
      continue;
    }
    clients_.push_back(Client{next_id_++, fd, false, {}, {}});
  }
}

void ControlServer::ReadFrom(Client& client, Handler& handler) {
  char buffer[512];
  while (client.fd >= 0) {
    const ssize_t n = ::recv(client.fd, buffer, sizeof buffer, MSG_DONTWAIT);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
      Close(client);
      return;
    }
    if (n < 0) break;
    client.input.append(buffer, static_cast<std::size_t>(n));
    if (client.input.size() > kMaxCommandBytes && client.input.find('\n') == std::string::npos) {
      Queue(client, "error command line too long", false);
      Flush(client);
      Close(client);
      return;
    }
  }
  std::size_t newline = 0;
  while (client.fd >= 0 && (newline = client.input.find('\n')) != std::string::npos) {
    const std::string line = client.input.substr(0, newline);
    client.input.erase(0, newline + 1);
    Result<Command> command = ParseCommand(line);
    if (!command) {
      Queue(client, "error " + command.error().message, false);
      continue;
    }
    switch (command->kind) {
      case CommandKind::kPose:
        Queue(client, handler.PoseReply(), false);
        break;
      case CommandKind::kStatus:
        Queue(client, handler.StatusReply(), false);
        break;
      case CommandKind::kSubscribe:
        client.subscribed = true;
        Queue(client, "ok subscribed", false);
        break;
      case CommandKind::kHelp:
        Queue(client, kHelp, false);
        break;
      case CommandKind::kSaveMap:
        if (std::optional<std::string> reply = handler.SaveMap(client.id, command->argument)) {
          Queue(client, *reply, false);
        }
        break;
    }
  }
  if (client.fd >= 0) Flush(client);
}

void ControlServer::Queue(Client& client, std::string_view line, bool droppable) {
  if (droppable && client.output.size() + line.size() + 1 > kMaxOutputBytes) {
    ++dropped_lines_;
    return;
  }
  client.output.append(line);
  client.output.push_back('\n');
}

void ControlServer::Flush(Client& client) {
  while (!client.output.empty()) {
    const ssize_t n =
        ::send(client.fd, client.output.data(), client.output.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return;
      Close(client);
      return;
    }
    client.output.erase(0, static_cast<std::size_t>(n));
  }
}

void ControlServer::Close(Client& client) {
  if (client.fd >= 0) ::close(client.fd);
  client.fd = -1;
}

void ControlServer::Reply(ClientId id, std::string_view line) {
  for (Client& client : clients_) {
    if (client.id == id && client.fd >= 0) {
      Queue(client, line, false);
      Flush(client);
    }
  }
}

void ControlServer::Broadcast(std::string_view line) {
  for (Client& client : clients_) {
    if (!client.subscribed || client.fd < 0) continue;
    Queue(client, line, true);
    Flush(client);
  }
  std::erase_if(clients_, [](const Client& client) { return client.fd < 0; });
}

}  // namespace doa::daemon
