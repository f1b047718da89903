#include "daemon/liveview/foxglove_protocol.h"

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>

namespace doa::liveview {
namespace {

using nlohmann::json;

std::string Dump(const json& value) {
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

// A protocol id: a JSON integer in [0, 2^32).
bool ReadId(const json& value, std::uint32_t& out) {
  if (value.is_number_unsigned()) {
    const auto id = value.get<std::uint64_t>();
    if (id > std::numeric_limits<std::uint32_t>::max()) return false;
    out = static_cast<std::uint32_t>(id);
    return true;
  }
  if (value.is_number_integer()) {
    const auto id = value.get<std::int64_t>();
    if (id < 0 || id > std::numeric_limits<std::uint32_t>::max()) return false;
    out = static_cast<std::uint32_t>(id);
    return true;
  }
  return false;
}

// Ops of the protocol this server does not offer, with the capability they need.
const char* CapabilityFor(std::string_view op) {
  if (op == "advertise" || op == "unadvertise") return "clientPublish";
  if (op == "getParameters" || op == "setParameters") return "parameters";
  if (op == "subscribeParameterUpdates" || op == "unsubscribeParameterUpdates") {
    return "parametersSubscribe";
  }
  if (op == "subscribeConnectionGraph" || op == "unsubscribeConnectionGraph") {
    return "connectionGraph";
  }
  if (op == "fetchAsset") return "assets";
  return nullptr;
}

}  // namespace

std::string ServerInfoJson(std::string_view name, std::string_view session_id) {
  return Dump(json{{"op", "serverInfo"},
                   {"name", name},
                   {"capabilities", json::array()},
                   {"metadata", json::object()},
                   {"sessionId", session_id}});
}

std::string AdvertiseJson(std::span<const ChannelInfo> channels) {
  json list = json::array();
  for (const ChannelInfo& channel : channels) {
    list.push_back({{"id", channel.id},
                    {"topic", channel.topic},
                    {"encoding", channel.encoding},
                    {"schemaName", channel.schema_name},
                    {"schema", channel.schema},
                    {"schemaEncoding", channel.schema_encoding}});
  }
  return Dump(json{{"op", "advertise"}, {"channels", std::move(list)}});
}

std::string StatusJson(StatusLevel level, std::string_view message) {
  return Dump(json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}});
}

std::string MessageDataFrame(std::uint32_t subscription_id, std::uint64_t log_time_ns,
                             std::string_view payload) {
  std::string frame;
  frame.reserve(13 + payload.size());
  frame.push_back('\x01');
  for (int i = 0; i < 4; ++i) frame.push_back(static_cast<char>(subscription_id >> (8 * i)));
  for (int i = 0; i < 8; ++i) frame.push_back(static_cast<char>(log_time_ns >> (8 * i)));
  frame.append(payload);
  return frame;
}

void ClientSession::Error(Reply& reply, const std::string& message) {
  ++bad_requests_;
  reply.status_json.push_back(StatusJson(StatusLevel::kError, message));
}

std::optional<std::uint32_t> ClientSession::SubscriptionFor(std::uint32_t channel) const {
  for (const auto& [subscription, subscribed_channel] : subscriptions_) {
    if (subscribed_channel == channel) return subscription;
  }
  return std::nullopt;
}

ClientSession::Reply ClientSession::HandleBinary(std::string_view bytes) {
  Reply reply;
  const int opcode = bytes.empty() ? -1 : static_cast<unsigned char>(bytes[0]);
  Error(reply, "binary message (opcode " + std::to_string(opcode) +
                   ") not accepted: this server offers no clientPublish or services capability");
  return reply;
}

ClientSession::Reply ClientSession::HandleText(std::string_view text) {
  Reply reply;
  const json message = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (message.is_discarded()) {
    Error(reply, "message is not valid JSON");
    return reply;
  }
  if (!message.is_object()) {
    Error(reply, "message is not a JSON object");
    return reply;
  }
  const auto op_field = message.find("op");
  if (op_field == message.end() || !op_field->is_string()) {
    Error(reply, "message has no string field \"op\"");
    return reply;
  }
  const std::string op = op_field->get<std::string>();
  if (op == "subscribe") {
    const auto list = message.find("subscriptions");
    if (list == message.end() || !list->is_array()) {
      Error(reply, "subscribe: \"subscriptions\" must be an array");
      return reply;
    }
    for (const json& entry : *list) {
      std::uint32_t id = 0;
      std::uint32_t channel = 0;
      if (!entry.is_object() || !entry.contains("id") || !entry.contains("channelId") ||
          !ReadId(entry["id"], id) || !ReadId(entry["channelId"], channel)) {
        Error(reply,
              "subscribe: each subscription needs integer \"id\" and \"channelId\" in "
              "[0, 2^32)");
        continue;
      }
      if (std::find(channels_.begin(), channels_.end(), channel) == channels_.end()) {
        Error(reply, "subscribe: channel " + std::to_string(channel) + " is not advertised");
        continue;
      }
      if (subscriptions_.count(id) != 0) {
        Error(reply, "subscribe: subscription id " + std::to_string(id) + " is already in use");
        continue;
      }
      if (SubscriptionFor(channel)) {
        Error(reply, "subscribe: channel " + std::to_string(channel) +
                         " is already subscribed (one subscription per channel)");
        continue;
      }
      subscriptions_[id] = channel;
      reply.subscribed.push_back(channel);
    }
    return reply;
  }
  if (op == "unsubscribe") {
    const auto list = message.find("subscriptionIds");
    if (list == message.end() || !list->is_array()) {
      Error(reply, "unsubscribe: \"subscriptionIds\" must be an array");
      return reply;
    }
    for (const json& entry : *list) {
      std::uint32_t id = 0;
      if (!ReadId(entry, id)) {
        Error(reply, "unsubscribe: subscription ids are integers in [0, 2^32)");
        continue;
      }
      if (subscriptions_.erase(id) == 0) {
        ++bad_requests_;
        reply.status_json.push_back(StatusJson(
            StatusLevel::kWarning, "unsubscribe: no subscription " + std::to_string(id)));
      }
    }
    return reply;
  }
  if (const char* capability = CapabilityFor(op)) {
    Error(reply, "op \"" + op + "\" needs the " + capability +
                     " capability, which this server does not offer");
    return reply;
  }
  Error(reply, "unknown op \"" + op + "\"");
  return reply;
}

}  // namespace doa::liveview
