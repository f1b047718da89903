#include "daemon/control_protocol.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

namespace doa::daemon {
namespace {

template <class T>
bool ParseNumber(std::string_view text, T& value) {
  if (text.empty()) return false;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) {
    text.remove_suffix(1);
  }
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  return text;
}

}  // namespace

std::string_view PoseKindName(PoseKind kind) {
  return kind == PoseKind::kScan ? "scan" : "odometry";
}

std::string_view PoseQualityName(PoseQuality quality) {
  switch (quality) {
    case PoseQuality::kTracking:
      return "tracking";
    case PoseQuality::kOdometryOnly:
      return "odometry-only";
    case PoseQuality::kHeld:
      return "held";
    case PoseQuality::kNone:
      break;
  }
  return "none";
}

std::string FormatPoseLine(const PoseMessage& m) {
  return fmt::format(
      "pose kind={} seq={} stamp_ns={} x_m={:.6f} y_m={:.6f} yaw_rad={:.6f} quality={}",
      PoseKindName(m.kind), m.sequence, m.stamp_ns, m.pose.x_m, m.pose.y_m, m.pose.yaw_rad,
      PoseQualityName(m.quality));
}

Result<ReplyLine> ParseReplyLine(std::string_view line) {
  line = Trim(line);
  ReplyLine reply;
  const std::size_t space = line.find(' ');
  reply.word = std::string(line.substr(0, space));
  if (reply.word.empty()) return Error{"empty reply line"};
  std::string_view rest = space == std::string_view::npos ? "" : line.substr(space + 1);
  while (!rest.empty()) {
    const std::size_t end = rest.find(' ');
    const std::string_view field = rest.substr(0, end);
    rest = end == std::string_view::npos ? "" : rest.substr(end + 1);
    if (field.empty()) continue;
    const std::size_t equals = field.find('=');
    if (equals == std::string_view::npos || equals == 0) {
      return Error{fmt::format("field \"{}\" is not key=value", field)};
    }
    reply.fields.emplace(std::string(field.substr(0, equals)),
                         std::string(field.substr(equals + 1)));
  }
  return reply;
}

Result<PoseMessage> ParsePoseLine(std::string_view line) {
  Result<ReplyLine> reply = ParseReplyLine(line);
  if (!reply) return reply.error();
  if (reply->word != "pose") return Error{fmt::format("not a pose line: \"{}\"", Trim(line))};
  PoseMessage m;
  const auto field = [&](std::string_view key) -> std::optional<std::string_view> {
    const auto it = reply->fields.find(key);
    if (it == reply->fields.end()) return std::nullopt;
    return std::string_view(it->second);
  };
  const auto number = [&](std::string_view key, auto& value) -> Status {
    const auto text = field(key);
    if (!text || !ParseNumber(*text, value)) {
      return Error{fmt::format("pose line: missing or bad {}", key)};
    }
    return Status::Ok();
  };
  for (Status status :
       {number("seq", m.sequence), number("stamp_ns", m.stamp_ns), number("x_m", m.pose.x_m),
        number("y_m", m.pose.y_m), number("yaw_rad", m.pose.yaw_rad)}) {
    if (!status) return status.error();
  }
  const auto kind = field("kind");
  if (kind == "scan") {
    m.kind = PoseKind::kScan;
  } else if (kind == "odometry") {
    m.kind = PoseKind::kOdometry;
  } else {
    return Error{"pose line: kind must be scan or odometry"};
  }
  const auto quality = field("quality");
  bool known_quality = false;
  for (PoseQuality q : {PoseQuality::kTracking, PoseQuality::kOdometryOnly, PoseQuality::kHeld,
                        PoseQuality::kNone}) {
    if (quality == PoseQualityName(q)) {
      m.quality = q;
      known_quality = true;
    }
  }
  if (!known_quality) return Error{"pose line: unknown quality"};
  return m;
}

Result<Command> ParseCommand(std::string_view line) {
  line = Trim(line);
  const std::size_t space = line.find(' ');
  const std::string_view word = line.substr(0, space);
  const std::string_view argument =
      space == std::string_view::npos ? std::string_view() : Trim(line.substr(space + 1));
  Command command;
  if (word == "pose") {
    command.kind = CommandKind::kPose;
  } else if (word == "status") {
    command.kind = CommandKind::kStatus;
  } else if (word == "subscribe") {
    command.kind = CommandKind::kSubscribe;
  } else if (word == "help") {
    command.kind = CommandKind::kHelp;
  } else if (word == "save-map") {
    if (argument.empty()) return Error{"save-map needs a PATH (map stem or .yaml path)"};
    command.kind = CommandKind::kSaveMap;
    command.argument = std::string(argument);
    return command;
  } else {
    return Error{fmt::format("unknown command \"{}\" (try help)", EscapeValue(word))};
  }
  if (!argument.empty()) {
    return Error{fmt::format("{} takes no argument", word)};
  }
  return command;
}

std::string EscapeValue(std::string_view value) {
  std::string escaped;
  escaped.reserve(value.size());
  for (char c : value) {
    escaped += (c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == '=') ? '_' : c;
  }
  return escaped;
}

}  // namespace doa::daemon
