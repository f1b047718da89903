// doa-slam's recordings in MCAP (mcap/README.md "Recording layout"): what the daemon received,
// exactly as it arrived, plus what it concluded. Inputs, each stamped on receipt:
//   /m10p/raw    "doa.m10p-bytes": the bytes of one serial read (log time = when its last byte
//                arrived, the stamp the lidar thread gave the read)
//   /can/frames  "doa.can-frame": one classic CAN frame, little-endian: u32 id (bit 31 set for a
//                29-bit id), u8 dlc, dlc data bytes (log time = receipt)
// Outputs, JSON in Foxglove's schemas (mcap/foxglove_json.h): /pose, /tf, /doa/factor, /status;
// a simulated run also has /ground_truth. The metadata record "doa.replay_meta" holds the
// replay folder's meta.txt keys (docs/replay-format.md) that a replay needs: lidar geometry and
// mounting, track width, the filter's update thresholds.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "common/result.h"
#include "drivers/can_odom/can_frame.h"
#include "mcap/mcap_format.h"
#include "mcap/mcap_writer.h"

namespace doa::mcap {

inline constexpr std::string_view kLidarTopic = "/m10p/raw";
inline constexpr std::string_view kLidarEncoding = "doa.m10p-bytes";
inline constexpr std::string_view kCanTopic = "/can/frames";
inline constexpr std::string_view kCanEncoding = "doa.can-frame";
inline constexpr std::string_view kPoseTopic = "/pose";
inline constexpr std::string_view kTfTopic = "/tf";
inline constexpr std::string_view kFactorTopic = "/doa/factor";
inline constexpr std::string_view kStatusTopic = "/status";
inline constexpr std::string_view kGroundTruthTopic = "/ground_truth";
inline constexpr std::string_view kReplayMetaName = "doa.replay_meta";
inline constexpr std::string_view kProfile = "doa-slam";

// A path that names an MCAP file rather than a replay folder: it ends in ".mcap".
bool IsMcapPath(std::string_view path);

inline constexpr std::size_t kMaxCanPayloadBytes = 4 + 1 + 8;
// Encodes into `out`, returns the bytes used.
std::size_t EncodeCanFrame(const can_odom::CanFrame& frame,
                           std::array<std::uint8_t, kMaxCanPayloadBytes>& out);
// `stamp_ns` becomes the frame's stamp. A wrong length or dlc > 8 is an error.
Result<can_odom::CanFrame> DecodeCanFrame(std::span<const std::uint8_t> payload,
                                          std::int64_t stamp_ns);

// The channels of a recording, created in this order (ids are the writer's).
struct RobotChannels {
  std::uint16_t lidar = 0;
  std::uint16_t can = 0;
  std::uint16_t pose = 0;
  std::uint16_t tf = 0;
  std::uint16_t factor = 0;
  std::uint16_t status = 0;
  std::uint16_t ground_truth = 0;  // only with `ground_truth`
};
struct RobotChannelOptions {
  std::string can_interface = "can0";
  bool outputs = true;        // /pose, /tf, /doa/factor, /status
  bool ground_truth = false;  // /ground_truth
};
Result<RobotChannels> AddRobotChannels(McapWriter& writer, const RobotChannelOptions& options);

// The "doa.replay_meta" record of a recording: read from the start of the file (it comes
// before the first chunk). An MCAP without it is an error naming the file.
Result<StringMap> ReadReplayMeta(const std::string& path);

}  // namespace doa::mcap
