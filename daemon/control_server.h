// The daemon's side of the control socket: a non-blocking AF_UNIX stream listener polled by the
// I/O thread. Commands arrive one a line (control_protocol.h); replies and the subscribed pose
// stream go out through a bounded per-client buffer. Every per-client resource is bounded
// (ControlLimits): a command line, the commands handled per poll round, the output buffer. A
// client that does not read its replies is disconnected once they outgrow its buffer; stream
// lines that do not fit are dropped; an idle client is closed. Everything is counted (ControlStats,
// in `status`).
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
#include "daemon/command_framer.h"
#include "daemon/control_protocol.h"

namespace doa::daemon {

struct ControlLimits {
  std::size_t max_clients = 8;
  // Replies and stream lines waiting for one client. Stream lines are dropped beyond half of it
  // (so replies always fit behind them); a reply that does not fit closes the client.
  std::size_t max_output_bytes = 64 * 1024;
  // Commands handled per client per poll round: one flooding client cannot hold the I/O thread.
  std::size_t commands_per_poll = 16;
  // A client that neither sends a command nor is subscribed for this long is closed (0: never).
  double idle_timeout_s = 300.0;
};

struct ControlStats {
  std::uint64_t accepted = 0;
  std::uint64_t refused = 0;               // beyond max_clients
  std::uint64_t commands = 0;              // command lines handled
  std::uint64_t stream_lines_dropped = 0;  // pose stream lines a slow subscriber lost
  std::uint64_t closed_slow = 0;           // replies outgrew max_output_bytes
  std::uint64_t closed_long_line = 0;      // a command line over kMaxCommandBytes
  std::uint64_t closed_idle = 0;           // idle_timeout_s without a command
};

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
                                                       const ControlLimits& limits);
  static Result<std::unique_ptr<ControlServer>> Listen(const std::string& path, unsigned mode,
                                                       std::size_t max_clients) {
    ControlLimits limits;
    limits.max_clients = max_clients;
    return Listen(path, mode, limits);
  }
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
  const ControlStats& stats() const { return stats_; }
  // Bytes held for all clients (input + output): bounded by max_clients × (max_output_bytes +
  // kMaxCommandBytes).
  std::size_t buffered_bytes() const;

 private:
  struct Client {
    ClientId id = 0;
    int fd = -1;
    bool subscribed = false;
    std::int64_t last_command_ns = 0;
    CommandFramer framer;
    std::string output;
    std::size_t output_sent = 0;  // bytes of `output` already sent
  };

  ControlServer(int listen_fd, std::string path, const ControlLimits& limits);
  void Accept(std::int64_t now_ns);
  void ReadFrom(Client& client, Handler& handler, std::int64_t now_ns);
  void Handle(Client& client, const std::string& line, Handler& handler);
  void Flush(Client& client);
  void Queue(Client& client, std::string_view line, bool droppable);
  bool Reading(const Client& client) const;
  std::size_t Pending(const Client& client) const {
    return client.output.size() - client.output_sent;
  }
  void Close(Client& client);

  int listen_fd_;
  std::string path_;
  ControlLimits limits_;
  ClientId next_id_ = 1;
  std::vector<Client> clients_;
  std::vector<pollfd> poll_fds_;
  std::string read_buffer_;
  std::string line_;
  ControlStats stats_;
};

}  // namespace doa::daemon
