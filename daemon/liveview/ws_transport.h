// The live view's WebSocket and HTTP server: Debian's websocketpp on standalone asio (the stack
// Foxglove's own C++ server uses), one thread of its own. It accepts at most max_clients
// connections that ask for the Foxglove subprotocol, hands their text and binary messages to a
// handler, serves plain HTTP GETs through the handler (the status page), and bounds what each
// client may have queued: a send that would exceed max_queued_bytes is dropped, never buffered.
// Frames that break the WebSocket protocol close that connection (counted); nothing a client
// sends can stop the server.
//
// This header is C++17 on purpose: websocketpp 0.8.2 does not build as C++20, so its one
// translation unit (ws_transport.cc) is compiled as C++17 and everything else only sees this.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace doa::liveview {

using ConnectionId = std::uint64_t;

struct HttpReply {
  int status = 404;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body = "not found\n";
};

// Called on the server thread only.
class TransportHandler {
 public:
  virtual ~TransportHandler() = default;
  virtual void OnOpen(ConnectionId id) = 0;
  virtual void OnClose(ConnectionId id) = 0;
  virtual void OnText(ConnectionId id, const std::string& text) = 0;
  virtual void OnBinary(ConnectionId id, const std::string& bytes) = 0;
  virtual HttpReply OnHttp(const std::string& path) = 0;
  // Every tick_ms, and soon after Wake().
  virtual void OnTick() = 0;
};

struct TransportOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 8765;  // 0: any free port
  std::size_t max_clients = 4;
  std::size_t max_queued_bytes = 2U << 20;
  std::size_t max_message_bytes = 64U << 10;
  int tick_ms = 20;
  std::string subprotocol = "foxglove.websocket.v1";
  bool serve_http = true;
  // Runs first on the server thread (the daemon applies [realtime.io] there: name, pin).
  std::function<void()> on_thread_start;
};

struct TransportStats {
  std::uint64_t accepted = 0;         // WebSocket connections opened
  std::uint64_t rejected = 0;         // refused: too many clients, or no Foxglove subprotocol
  std::uint64_t protocol_errors = 0;  // connections closed for a bad frame / oversized message
  std::uint64_t http_requests = 0;
  std::uint64_t open = 0;  // connections open now
};

enum class SendResult { kSent, kDropped, kGone };

class WsTransport {
 public:
  // Binds and listens; nullptr with `error` set on failure. Nothing is accepted before Run().
  static std::unique_ptr<WsTransport> Listen(const TransportOptions& options,
                                             TransportHandler& handler, std::string& error);
  virtual ~WsTransport() = default;

  // Starts the server thread (once the handler can take calls). Once only.
  virtual void Run() = 0;

  virtual std::uint16_t port() const = 0;  // the bound port
  // Server thread only (from the handler's callbacks).
  virtual SendResult SendText(ConnectionId id, const std::string& text) = 0;
  virtual SendResult SendBinary(ConnectionId id, const std::string& bytes) = 0;
  virtual void Close(ConnectionId id, const std::string& reason) = 0;
  // Any thread: OnTick runs soon on the server thread.
  virtual void Wake() = 0;
  // Any thread but the server's: closes every connection, stops and joins. Idempotent.
  virtual void Stop() = 0;
  // Any thread.
  virtual TransportStats stats() const = 0;
};

}  // namespace doa::liveview
