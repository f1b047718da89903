// The line protocol of doa-slamd's Unix socket (documented in daemon/README.md): a client sends
// one command a line; every reply is one line of space-separated key=value fields after a
// leading word ("pose", "status", "ok", "error"). Text keeps it readable with socat/nc and
// trivially parsable from any language.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "common/pose2d.h"
#include "common/result.h"

namespace doa::daemon {

inline constexpr std::size_t kMaxCommandBytes = 1024;

// Where a published pose comes from.
enum class PoseKind : std::uint8_t {
  kScan,      // the filter's best particle at a scan's stamp (scan rate, ~12 Hz)
  kOdometry,  // the latest scan pose moved on by the odometry since (odometry rate, 50 Hz)
};

// What the published pose can be trusted for (also in `status`).
enum class PoseQuality : std::uint8_t {
  kTracking,      // scan poses are arriving
  kOdometryOnly,  // lidar silent: the pose is dead reckoning from the last scan pose
  kHeld,          // odometry silent: scans are held; the pose is the last one computed
  kNone,          // nothing computed yet
};

struct PoseMessage {
  PoseKind kind = PoseKind::kScan;
  PoseQuality quality = PoseQuality::kNone;
  std::uint64_t sequence = 0;  // per kind, increases by one per published pose
  std::int64_t stamp_ns = 0;   // CLOCK_MONOTONIC (or the replay's clock) of the pose
  Pose2D pose;                 // map frame
};

std::string_view PoseKindName(PoseKind kind);
std::string_view PoseQualityName(PoseQuality quality);

// "pose kind=scan seq=12 stamp_ns=... x_m=... y_m=... yaw_rad=... quality=tracking"
std::string FormatPoseLine(const PoseMessage& message);
Result<PoseMessage> ParsePoseLine(std::string_view line);

// Splits "word k1=v1 k2=v2" into the word and the fields; a field without '=' is an error.
struct ReplyLine {
  std::string word;
  std::map<std::string, std::string, std::less<>> fields;
};
Result<ReplyLine> ParseReplyLine(std::string_view line);

// Commands a client may send.
enum class CommandKind : std::uint8_t { kPose, kStatus, kSaveMap, kSubscribe, kHelp };
struct Command {
  CommandKind kind = CommandKind::kHelp;
  std::string argument;  // save-map PATH
};
Result<Command> ParseCommand(std::string_view line);

// Escaping for values in key=value fields: a value never contains spaces or newlines.
std::string EscapeValue(std::string_view value);

}  // namespace doa::daemon
