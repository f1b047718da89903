// The Foxglove WebSocket protocol v1 (subprotocol foxglove.websocket.v1, as
// @foxglove/ws-protocol and Foxglove Studio speak it): the server's JSON messages (serverInfo,
// advertise, status), the binary Message Data frame, and a client's requests. Pure functions
// and one small per-client state, so they are unit-tested and fuzzed without a socket.
//
// This server offers no optional capability (no clientPublish, parameters, services, ...): a
// client may subscribe and unsubscribe. Everything else gets a status message with level
// error saying why, and is otherwise ignored; nothing a client sends is fatal to the server.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace doa::liveview {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";

struct ChannelInfo {
  std::uint32_t id = 0;
  std::string topic;
  std::string schema_name;  // "foxglove.PoseInFrame"
  std::string schema;       // the JSON Schema text
  std::string encoding = "json";
  std::string schema_encoding = "jsonschema";
};

enum class StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };

std::string ServerInfoJson(std::string_view name, std::string_view session_id);
std::string AdvertiseJson(std::span<const ChannelInfo> channels);
std::string StatusJson(StatusLevel level, std::string_view message);
// Opcode 0x01, u32 subscription id, u64 log time (ns), payload; little-endian.
std::string MessageDataFrame(std::uint32_t subscription_id, std::uint64_t log_time_ns,
                             std::string_view payload);

// One client's subscriptions, and what it asked for.
class ClientSession {
 public:
  // `channels` are the ids the server advertised.
  explicit ClientSession(std::vector<std::uint32_t> channels) : channels_(std::move(channels)) {}

  struct Reply {
    std::vector<std::string> status_json;   // status messages to send back (in order)
    std::vector<std::uint32_t> subscribed;  // channels newly subscribed (send latched data)
  };
  // A text message from the client.
  Reply HandleText(std::string_view text);
  // A binary message from the client (this server accepts none).
  Reply HandleBinary(std::string_view bytes);

  // The subscription id the client chose for `channel`, if subscribed.
  std::optional<std::uint32_t> SubscriptionFor(std::uint32_t channel) const;
  std::size_t subscription_count() const { return subscriptions_.size(); }
  std::uint64_t bad_requests() const { return bad_requests_; }

 private:
  void Error(Reply& reply, const std::string& message);
  std::vector<std::uint32_t> channels_;
  std::map<std::uint32_t, std::uint32_t> subscriptions_;  // subscription id -> channel id
  std::uint64_t bad_requests_ = 0;
};

}  // namespace doa::liveview
