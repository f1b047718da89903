// Compiled as C++17 (websocketpp 0.8.2); see ws_transport.h.
#include "daemon/liveview/ws_transport.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <thread>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace doa::liveview {
namespace {

using Server = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;

class AsioTransport final : public WsTransport {
 public:
  AsioTransport(const TransportOptions& options, TransportHandler& handler)
      : options_(options), handler_(handler), timer_(io_) {}
  ~AsioTransport() override { Stop(); }
  AsioTransport(const AsioTransport&) = delete;
  AsioTransport& operator=(const AsioTransport&) = delete;

  bool Init(std::string& error) {
    websocketpp::lib::error_code ec;
    server_.clear_access_channels(websocketpp::log::alevel::all);
    server_.clear_error_channels(websocketpp::log::elevel::all);
    server_.init_asio(&io_, ec);
    if (ec) return Fail(error, "init: " + ec.message());
    server_.set_reuse_addr(true);
    server_.set_max_message_size(options_.max_message_bytes);
    server_.set_max_http_body_size(options_.max_message_bytes);
    server_.set_socket_init_handler([](Handle, asio::ip::tcp::socket& socket) {
      asio::error_code ignored;
      socket.set_option(asio::ip::tcp::no_delay(true), ignored);
    });
    server_.set_validate_handler([this](Handle hdl) { return Validate(hdl); });
    server_.set_open_handler([this](Handle hdl) { Opened(hdl); });
    server_.set_close_handler([this](Handle hdl) { Closed(hdl); });
    server_.set_fail_handler([this](Handle hdl) { Failed(hdl); });
    server_.set_message_handler(
        [this](Handle hdl, Server::message_ptr message) { Received(hdl, message); });
    server_.set_http_handler([this](Handle hdl) { Http(hdl); });
    const asio::ip::address address = asio::ip::make_address(options_.bind_address, ec);
    if (ec) return Fail(error, "bind_address \"" + options_.bind_address + "\": " + ec.message());
    server_.listen(asio::ip::tcp::endpoint(address, options_.port), ec);
    if (ec) {
      return Fail(error, "cannot listen on " + options_.bind_address + ":" +
                             std::to_string(options_.port) + ": " + ec.message());
    }
    const asio::ip::tcp::endpoint local = server_.get_local_endpoint(ec);
    if (ec) return Fail(error, "local endpoint: " + ec.message());
    port_ = local.port();
    server_.start_accept(ec);
    if (ec) return Fail(error, "accept: " + ec.message());
    ArmTimer();
    return true;
  }

  void Run() override {
    if (thread_.joinable() || stopped_.load()) return;
    thread_ = std::thread([this] {
      if (options_.on_thread_start) options_.on_thread_start();
      RunLoop();
    });
  }

  std::uint16_t port() const override { return port_; }

  SendResult SendText(ConnectionId id, const std::string& text) override {
    return Send(id, text, websocketpp::frame::opcode::text);
  }
  SendResult SendBinary(ConnectionId id, const std::string& bytes) override {
    return Send(id, bytes, websocketpp::frame::opcode::binary);
  }

  void Close(ConnectionId id, const std::string& reason) override {
    const auto it = by_id_.find(id);
    if (it == by_id_.end()) return;
    websocketpp::lib::error_code ec;
    server_.close(it->second, websocketpp::close::status::policy_violation, reason, ec);
  }

  void Wake() override {
    if (wake_pending_.exchange(true)) return;
    asio::post(io_, [this] {
      wake_pending_ = false;
      handler_.OnTick();
    });
  }

  void Stop() override {
    if (stopped_.exchange(true)) return;
    if (!thread_.joinable()) return;
    asio::post(io_, [this] {
      websocketpp::lib::error_code ec;
      server_.stop_listening(ec);
      for (const auto& [id, hdl] : by_id_) {
        server_.close(hdl, websocketpp::close::status::going_away, "doa-slamd stopping", ec);
      }
      // Give the close frames a moment, then end the loop.
      auto grace = std::make_shared<asio::steady_timer>(io_, std::chrono::milliseconds(200));
      grace->async_wait([this, grace](const asio::error_code&) { io_.stop(); });
    });
    thread_.join();
  }

  TransportStats stats() const override {
    const std::lock_guard<std::mutex> lock(stats_mutex_);
    return stats_;
  }

 private:
  static bool Fail(std::string& error, const std::string& message) {
    error = message;
    return false;
  }

  void RunLoop() {
    while (!stopped_.load() || !io_.stopped()) {
      try {
        io_.run();
        break;
      } catch (const std::exception&) {
        // A handler threw: the connection it served is lost, the server goes on.
        if (stopped_.load()) break;
      }
    }
  }

  void ArmTimer() {
    timer_.expires_after(std::chrono::milliseconds(options_.tick_ms));
    timer_.async_wait([this](const asio::error_code& ec) {
      if (ec || stopped_.load()) return;
      handler_.OnTick();
      ArmTimer();
    });
  }

  bool Validate(Handle hdl) {
    websocketpp::lib::error_code ec;
    Server::connection_ptr connection = server_.get_con_from_hdl(hdl, ec);
    if (ec) return false;
    const auto& requested = connection->get_requested_subprotocols();
    const bool foxglove =
        std::find(requested.begin(), requested.end(), options_.subprotocol) != requested.end();
    if (by_id_.size() >= options_.max_clients || !foxglove) {
      connection->set_status(by_id_.size() >= options_.max_clients
                                 ? websocketpp::http::status_code::service_unavailable
                                 : websocketpp::http::status_code::bad_request);
      connection->set_body(foxglove ? "too many live-view clients\n"
                                    : "ask for the subprotocol " + options_.subprotocol + "\n");
      const std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.rejected;
      return false;
    }
    connection->select_subprotocol(options_.subprotocol, ec);
    return !ec;
  }

  void Opened(Handle hdl) {
    const ConnectionId id = ++next_id_;
    by_id_[id] = hdl;
    by_handle_[hdl] = id;
    {
      const std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.accepted;
      stats_.open = by_id_.size();
    }
    handler_.OnOpen(id);
  }

  void Closed(Handle hdl) {
    const auto it = by_handle_.find(hdl);
    if (it == by_handle_.end()) return;
    const ConnectionId id = it->second;
    websocketpp::lib::error_code ec;
    Server::connection_ptr connection = server_.get_con_from_hdl(hdl, ec);
    bool protocol_error = false;
    if (!ec) {
      const auto code = connection->get_local_close_code();
      protocol_error = code == websocketpp::close::status::protocol_error ||
                       code == websocketpp::close::status::message_too_big ||
                       code == websocketpp::close::status::invalid_payload ||
                       code == websocketpp::close::status::unsupported_data;
    }
    by_handle_.erase(it);
    by_id_.erase(id);
    {
      const std::lock_guard<std::mutex> lock(stats_mutex_);
      if (protocol_error) ++stats_.protocol_errors;
      stats_.open = by_id_.size();
    }
    handler_.OnClose(id);
  }

  void Failed(Handle hdl) {
    // A connection that failed after opening (a broken frame, a reset) closes here.
    const auto it = by_handle_.find(hdl);
    if (it == by_handle_.end()) return;
    const ConnectionId id = it->second;
    by_handle_.erase(it);
    by_id_.erase(id);
    {
      const std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.protocol_errors;
      stats_.open = by_id_.size();
    }
    handler_.OnClose(id);
  }

  void Received(Handle hdl, const Server::message_ptr& message) {
    const auto it = by_handle_.find(hdl);
    if (it == by_handle_.end()) return;
    if (message->get_opcode() == websocketpp::frame::opcode::text) {
      handler_.OnText(it->second, message->get_payload());
    } else {
      handler_.OnBinary(it->second, message->get_payload());
    }
  }

  void Http(Handle hdl) {
    websocketpp::lib::error_code ec;
    Server::connection_ptr connection = server_.get_con_from_hdl(hdl, ec);
    if (ec) return;
    {
      const std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.http_requests;
    }
    HttpReply reply;
    if (!options_.serve_http) {
      reply.status = 404;
      reply.body = "the status page is off ([liveview] status_page = false)\n";
    } else if (connection->get_request().get_method() != "GET") {
      reply.status = 405;
      reply.body = "only GET\n";
    } else {
      std::string path = connection->get_resource();
      path = path.substr(0, path.find('?'));
      reply = handler_.OnHttp(path);
    }
    connection->set_status(static_cast<websocketpp::http::status_code::value>(reply.status));
    connection->replace_header("Content-Type", reply.content_type);
    connection->replace_header("Cache-Control", "no-store");
    connection->set_body(reply.body);
  }

  SendResult Send(ConnectionId id, const std::string& payload,
                  websocketpp::frame::opcode::value opcode) {
    const auto it = by_id_.find(id);
    if (it == by_id_.end()) return SendResult::kGone;
    websocketpp::lib::error_code ec;
    Server::connection_ptr connection = server_.get_con_from_hdl(it->second, ec);
    if (ec) return SendResult::kGone;
    const std::size_t queued = connection->get_buffered_amount();
    if (queued > 0 && queued + payload.size() > options_.max_queued_bytes) {
      return SendResult::kDropped;
    }
    server_.send(it->second, payload, opcode, ec);
    return ec ? SendResult::kGone : SendResult::kSent;
  }

  TransportOptions options_;
  TransportHandler& handler_;
  asio::io_context io_;
  Server server_;
  asio::steady_timer timer_;
  std::thread thread_;
  std::atomic<bool> stopped_{false};
  std::atomic<bool> wake_pending_{false};
  std::uint16_t port_ = 0;
  ConnectionId next_id_ = 0;
  std::map<ConnectionId, Handle> by_id_;
  std::map<Handle, ConnectionId, std::owner_less<Handle>> by_handle_;
  mutable std::mutex stats_mutex_;
  TransportStats stats_;
};

}  // namespace

std::unique_ptr<WsTransport> WsTransport::Listen(const TransportOptions& options,
                                                 TransportHandler& handler, std::string& error) {
  auto transport = std::make_unique<AsioTransport>(options, handler);
  if (!transport->Init(error)) return nullptr;
  return transport;
}

}  // namespace doa::liveview
