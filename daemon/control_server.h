// The daemon's side of the control socket: a non-blocking AF_UNIX stream listener polled by the
// I/O thread. Commands arrive one a line (control_protocol.h); replies and the subscribed pose
// stream go out through a bounded per-client buffer, so a stalled client loses stream lines
// (counted) instead of stalling the daemon.
#pragma once

#include <poll.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.h"
#include "daemon/control_protocol.h"

namespace doa::daemon {

class ControlServer {
 public:
  using ClientId = std::uint64_t;

  class Handler {
   public:
    virtual ~Handler() = default;
    virtual std::string PoseReply() = 0;
    virtual std::string StatusReply() = 0;
    // The reply now, or nullopt when it comes later through ControlServer::Reply (a map save
    // runs on other threads).
    virtual std::optional<std::string> SaveMap(ClientId client, const std::string& path) = 0;
  };

  // Binds `path` (a stale socket file there is replaced) with permission bits `mode`.
  static Result<std::unique_ptr<ControlServer>> Listen(const std::string& path, unsigned mode,
                                                       std::size_t max_clients);
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  // Waits up to timeout_ms for the socket, the clients or `extra_fd` (-1: none), handles what is
  // ready and returns whether extra_fd is readable.
  bool Poll(int timeout_ms, int extra_fd, Handler& handler);

  void Reply(ClientId client, std::string_view line);
  // One line to every subscribed client.
  void Broadcast(std::string_view line);

  const std::string& path() const { return path_; }
  std::size_t client_count() const { return clients_.size(); }
  std::uint64_t dropped_lines() const { return dropped_lines_; }

 private:
  struct Client {
    ClientId id = 0;
    int fd = -1;
    bool subscribed = false;
    std::string input;
    std::string output;
  };
  static constexpr std::size_t kMaxOutputBytes = 64 * 1024;

  ControlServer(int listen_fd, std::string path, std::size_t max_clients);
  void Accept();
  void ReadFrom(Client& client, Handler& handler);
  void Flush(Client& client);
  void Queue(Client& client, std::string_view line, bool droppable);
  void Close(Client& client);

  int listen_fd_;
  std::string path_;
  std::size_t max_clients_;
  ClientId next_id_ = 1;
  std::vector<Client> clients_;
  std::vector<pollfd> poll_fds_;
  std::uint64_t dropped_lines_ = 0;
};

}  // namespace doa::daemon
