#include "mcap/robot_log.h"

#include "mcap/foxglove_json.h"
#include "mcap/mcap_reader.h"

namespace doa::mcap {

bool IsMcapPath(std::string_view path) { return path.ends_with(".mcap"); }

std::size_t EncodeCanFrame(const can_odom::CanFrame& frame,
                           std::array<std::uint8_t, kMaxCanPayloadBytes>& out) {
  const std::uint32_t id =
      (frame.id & can_odom::kMaxExtendedId) | (frame.extended_id ? 0x80000000U : 0U);
  for (int i = 0; i < 4; ++i)
    out[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(id >> (8 * i));
  const std::uint8_t dlc = frame.dlc > 8 ? 8 : frame.dlc;
  out[4] = dlc;
  for (std::uint8_t i = 0; i < dlc; ++i) out[5U + i] = frame.data[i];
  return 5U + dlc;
}

Result<can_odom::CanFrame> DecodeCanFrame(std::span<const std::uint8_t> payload,
                                          std::int64_t stamp_ns) {
  if (payload.size() < 5) return Error{"CAN frame payload shorter than 5 bytes"};
  can_odom::CanFrame frame;
  std::uint32_t id = 0;
  for (int i = 0; i < 4; ++i) id |= std::uint32_t{payload[static_cast<std::size_t>(i)]} << (8 * i);
  frame.extended_id = (id & 0x80000000U) != 0;
  frame.id = id & 0x7FFFFFFFU;
  if (frame.id > (frame.extended_id ? can_odom::kMaxExtendedId : can_odom::kMaxStandardId)) {
    return Error{"CAN frame id " + std::to_string(frame.id) + " out of range"};
  }
  frame.dlc = payload[4];
  if (frame.dlc > 8) return Error{"CAN frame dlc " + std::to_string(frame.dlc) + " above 8"};
  if (payload.size() != 5U + frame.dlc) {
    return Error{"CAN frame payload of " + std::to_string(payload.size()) + " bytes for dlc " +
                 std::to_string(frame.dlc)};
  }
  for (std::uint8_t i = 0; i < frame.dlc; ++i) frame.data[i] = payload[5U + i];
  frame.stamp_ns = stamp_ns;
  return frame;
}

Result<RobotChannels> AddRobotChannels(McapWriter& writer, const RobotChannelOptions& options) {
  RobotChannels channels;
  auto lidar = writer.AddChannel(0, std::string(kLidarTopic), std::string(kLidarEncoding),
                                 {{"device", "LSlidar M10P"}});
  if (!lidar.ok()) return lidar.error();
  channels.lidar = *lidar;
  auto can = writer.AddChannel(0, std::string(kCanTopic), std::string(kCanEncoding),
                               {{"interface", options.can_interface}});
  if (!can.ok()) return can.error();
  channels.can = *can;
  const auto json_channel = [&](std::string_view topic, std::string_view schema_name,
                                std::uint16_t& id) -> Status {
    auto schema = writer.AddSchema(std::string(schema_name), "jsonschema",
                                   std::string(SchemaText(schema_name)));
    if (!schema.ok()) return schema.error();
    auto channel = writer.AddChannel(*schema, std::string(topic), "json");
    if (!channel.ok()) return channel.error();
    id = *channel;
    return Status::Ok();
  };
  if (options.outputs) {
    for (const auto& [topic, schema, id] :
         {std::tuple{kPoseTopic, "foxglove.PoseInFrame", &channels.pose},
          std::tuple{kTfTopic, "foxglove.FrameTransform", &channels.tf},
          std::tuple{kFactorTopic, "doa.DegeneracyFactor", &channels.factor},
          std::tuple{kStatusTopic, "foxglove.Log", &channels.status}}) {
      if (Status s = json_channel(topic, schema, *id); !s) return s.error();
    }
  }
  if (options.ground_truth) {
    if (Status s = json_channel(kGroundTruthTopic, "foxglove.PoseInFrame", channels.ground_truth);
        !s) {
      return s.error();
    }
  }
  return channels;
}

Result<StringMap> ReadReplayMeta(const std::string& path) {
  ReaderOptions options;
  options.topics = {std::string(kLidarTopic)};
  auto reader = McapReader::Open(path, options);
  if (!reader.ok()) return reader.error();
  // Records before the first message: the header, channels, metadata.
  MessageView message;
  Result<bool> next = (*reader)->Next(message);
  if (!next.ok()) return next.error();
  const Metadata* meta = (*reader)->FindMetadata(std::string(kReplayMetaName));
  if (meta == nullptr) {
    return Error{path + ": no \"" + std::string(kReplayMetaName) +
                 "\" metadata record before the first lidar message (not a doa-slam recording?)"};
  }
  return meta->values;
}

}  // namespace doa::mcap
