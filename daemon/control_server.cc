#include "daemon/control_server.h"

#include <fmt/format.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/monotonic_clock.h"

namespace doa::daemon {
namespace {

Error SystemError(std::string_view what, const std::string& path) {
  return Error{fmt::format("{} {}: {}", what, path, std::strerror(errno))};
}

constexpr std::string_view kHelp = "ok commands=pose,status,subscribe,save-map,help";
// One recv per client per poll round: ~70 commands at most, framed before the next read.
constexpr std::size_t kReadChunkBytes = 4096;

}  // namespace

Result<std::unique_ptr<ControlServer>> ControlServer::Listen(const std::string& path, unsigned mode,
                                                             const ControlLimits& limits) {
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
  return std::unique_ptr<ControlServer>(new ControlServer(fd, path, limits));
}

ControlServer::ControlServer(int listen_fd, std::string path, const ControlLimits& limits)
    : listen_fd_(listen_fd), path_(std::move(path)), limits_(limits) {
  read_buffer_.resize(kReadChunkBytes);
}

ControlServer::~ControlServer() {
  for (Client& client : clients_) {
    if (client.fd >= 0) ::close(client.fd);
  }
  ::close(listen_fd_);
  ::unlink(path_.c_str());
}

std::size_t ControlServer::buffered_bytes() const {
  std::size_t bytes = 0;
  for (const Client& client : clients_)
    bytes += client.output.size() + client.framer.buffered_bytes();
  return bytes;
}

bool ControlServer::Reading(const Client& client) const { return client.fd >= 0; }

bool ControlServer::Poll(int timeout_ms, int extra_fd, Handler& handler) {
  std::int64_t now_ns = MonotonicNowNs();
  if (limits_.idle_timeout_s > 0) {
    const std::int64_t idle_ns = SecondsToNs(limits_.idle_timeout_s);
    for (Client& client : clients_) {
      if (!client.subscribed && now_ns - client.last_command_ns > idle_ns) {
        ++stats_.closed_idle;
        Close(client);
      }
    }
    std::erase_if(clients_, [](const Client& client) { return client.fd < 0; });
  }
  poll_fds_.clear();
  poll_fds_.push_back({listen_fd_, POLLIN, 0});
  poll_fds_.push_back({extra_fd, POLLIN, 0});
  for (const Client& client : clients_) {
    // Framed lines left over from the last round are handled without waiting.
    if (Reading(client) && !client.framer.idle()) timeout_ms = 0;
    const short events =
        static_cast<short>((Reading(client) ? POLLIN : 0) | (Pending(client) > 0 ? POLLOUT : 0));
    poll_fds_.push_back({client.fd, events, 0});
  }
  const int ready = ::poll(poll_fds_.data(), poll_fds_.size(), timeout_ms);
  if (ready < 0) return false;  // EINTR (a signal: the caller looks at its flag)
  now_ns = MonotonicNowNs();
  const bool extra_ready = extra_fd >= 0 && (poll_fds_[1].revents & POLLIN) != 0;
  // Clients first (their indices match poll_fds_ only before Accept/Close change the list).
  for (std::size_t i = 0; i < clients_.size(); ++i) {
    const short revents = poll_fds_[i + 2].revents;
    Client& client = clients_[i];
    if ((revents & POLLOUT) != 0) Flush(client);
    if ((revents & (POLLHUP | POLLERR)) != 0 && !Reading(client)) {
      Close(client);  // gone, and nothing more will be read from it
      continue;
    }
    if (client.fd >= 0 && Reading(client)) {
      ReadFrom(client, handler, (revents & (POLLIN | POLLHUP | POLLERR)) != 0 ? now_ns : 0);
    }
  }
  std::erase_if(clients_, [](const Client& client) { return client.fd < 0; });
  if ((poll_fds_[0].revents & POLLIN) != 0) Accept(now_ns);
  return extra_ready;
}

void ControlServer::Accept(std::int64_t now_ns) {
  while (true) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;  // EAGAIN: no more pending connections
    if (clients_.size() >= limits_.max_clients) {
      const std::string line = "error too many clients\n";
      [[maybe_unused]] const ssize_t n = ::send(fd, line.data(), line.size(), MSG_NOSIGNAL);
      ::close(fd);
      ++stats_.refused;
      continue;
    }
    Client client;
    client.id = next_id_++;
    client.fd = fd;
    client.last_command_ns = now_ns;
    clients_.push_back(std::move(client));
    ++stats_.accepted;
  }
}

// Handles up to commands_per_poll lines: those framed in an earlier round first, then at most
// one recv's worth. `readable_ns` != 0: the socket was reported readable.
void ControlServer::ReadFrom(Client& client, Handler& handler, std::int64_t readable_ns) {
  bool may_read = readable_ns != 0;
  std::size_t handled = 0;
  while (client.fd >= 0 && handled < limits_.commands_per_poll && Reading(client)) {
    switch (client.framer.Take(line_)) {
      case CommandFramer::Next::kLine:
        ++handled;
        client.last_command_ns = MonotonicNowNs();
        Handle(client, line_, handler);
        continue;
      case CommandFramer::Next::kTooLong:
        Queue(client, "error command line too long", false);
        Flush(client);
        ++stats_.closed_long_line;
        Close(client);
        return;
      case CommandFramer::Next::kNone:
        break;
    }
    if (!may_read) break;
    may_read = false;
    const ssize_t n = ::recv(client.fd, read_buffer_.data(), read_buffer_.size(), MSG_DONTWAIT);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
      Close(client);  // the client hung up (a reply still queued for it has no reader)
      return;
    }
    if (n < 0) break;
    client.framer.Feed(std::string_view(read_buffer_.data(), static_cast<std::size_t>(n)));
  }
  if (client.fd >= 0) Flush(client);
}

void ControlServer::Handle(Client& client, const std::string& line, Handler& handler) {
  ++stats_.commands;
  Result<Command> command = ParseCommand(line);
  if (!command) {
    Queue(client, "error " + command.error().message, false);
    return;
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

void ControlServer::Queue(Client& client, std::string_view line, bool droppable) {
  if (client.fd < 0) return;
  const std::size_t after = Pending(client) + line.size() + 1;
  if (droppable && after > limits_.max_output_bytes / 2) {
    ++stats_.stream_lines_dropped;
    return;
  }
  if (after > limits_.max_output_bytes) {
    // Replies it does not read: the client goes, the daemon's memory stays bounded.
    ++stats_.closed_slow;
    Close(client);
    return;
  }
  if (client.output_sent > 0) {
    client.output.erase(0, client.output_sent);
    client.output_sent = 0;
  }
  client.output.append(line);
  client.output.push_back('\n');
}

void ControlServer::Flush(Client& client) {
  while (client.fd >= 0 && Pending(client) > 0) {
    const ssize_t n = ::send(client.fd, client.output.data() + client.output_sent, Pending(client),
                             MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return;
      Close(client);
      return;
    }
    client.output_sent += static_cast<std::size_t>(n);
  }
  if (client.output_sent == client.output.size()) {
    client.output.clear();
    client.output_sent = 0;
  }
}

void ControlServer::Close(Client& client) {
  if (client.fd >= 0) ::close(client.fd);
  client.fd = -1;
  client.output.clear();
  client.output.shrink_to_fit();
  client.output_sent = 0;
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
