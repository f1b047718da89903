#include "mcap/folder_to_mcap.h"

#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <vector>

#include "common/monotonic_clock.h"
#include "common/tum_trajectory.h"
#include "drivers/can_odom/candump_log.h"
#include "drivers/m10p/m10p_index.h"
#include "mcap/foxglove_json.h"
#include "mcap/robot_log.h"

namespace doa::mcap {

Result<StringMap> ReadMetaFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) return Error{"cannot open " + path};
  StringMap meta;
  std::string line;
  int number = 0;
  while (std::getline(file, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    const std::size_t equals = line.find('=');
    if (equals == std::string::npos || equals == 0) {
      return Error{path + ":" + std::to_string(number) + ": expected key=value"};
    }
    meta[line.substr(0, equals)] = line.substr(equals + 1);
  }
  return meta;
}

Result<ConvertSummary> ConvertReplayFolder(const std::string& folder, const std::string& out_path,
                                           const WriterOptions& options) {
  auto meta = ReadMetaFile(folder + "/meta.txt");
  if (!meta.ok()) return Error{folder + ": not a replay folder: " + meta.error().message};
  auto index = m10p::ReadM10pIndexFile(folder + "/m10p.index");
  if (!index.ok()) return index.error();
  const std::string bin_path = folder + "/m10p.bin";
  std::ifstream bin(bin_path, std::ios::binary);
  if (!bin) return Error{"cannot open " + bin_path};
  std::error_code error;
  const auto bin_size = static_cast<std::uint64_t>(std::filesystem::file_size(bin_path, error));
  if (error) return Error{"cannot stat " + bin_path + ": " + error.message()};
  auto candump = can_odom::CandumpFileReader::Open(folder + "/odom.candump");
  if (!candump.ok()) return candump.error();
  Trajectory truth;
  const std::string gt_path = folder + "/gt.tum";
  if (std::filesystem::exists(gt_path, error)) {
    auto read = ReadTumFile(gt_path);
    if (!read.ok()) return read.error();
    truth = std::move(*read);
  }

  WriterOptions writer_options = options;
  if (writer_options.profile.empty()) writer_options.profile = std::string(kProfile);
  auto writer = McapWriter::Create(out_path, writer_options);
  if (!writer.ok()) return writer.error();
  RobotChannelOptions channel_options;
  channel_options.can_interface = meta->count("can_interface") ? meta->at("can_interface") : "can0";
  channel_options.outputs = false;
  channel_options.ground_truth = !truth.empty();
  auto channels = AddRobotChannels(**writer, channel_options);
  if (!channels.ok()) return channels.error();
  StringMap replay_meta = *meta;
  replay_meta["recorded_by"] = "doa-mcap convert (replay folder " + folder + ")";
  if (Status s = (*writer)->AddMetadata(std::string(kReplayMetaName), replay_meta); !s) {
    return s.error();
  }

  ConvertSummary summary;
  std::optional<can_odom::CanFrame> frame;
  bool candump_done = false;
  std::size_t packet = 0;
  std::size_t truth_next = 0;
  std::vector<std::uint8_t> bytes;
  constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
  for (;;) {
    if (!frame && !candump_done) {
      auto next = candump->Next();
      if (!next.ok()) return next.error();
      frame = *next;
      candump_done = !frame.has_value();
    }
    const std::int64_t packet_ns = packet < index->size() ? (*index)[packet].stamp_ns : kNever;
    const std::int64_t frame_ns = frame ? frame->stamp_ns : kNever;
    const std::int64_t truth_ns =
        truth_next < truth.size() ? SecondsToNs(truth[truth_next].stamp_s) : kNever;
    if (packet_ns == kNever && frame_ns == kNever && truth_ns == kNever) break;
    // CAN first on equal stamps, as the simulator emits and the folder reader merges them.
    if (frame_ns <= packet_ns && frame_ns <= truth_ns) {
      std::array<std::uint8_t, kMaxCanPayloadBytes> payload{};
      const std::size_t n = EncodeCanFrame(*frame, payload);
      const auto stamp = static_cast<std::uint64_t>(std::max<std::int64_t>(frame_ns, 0));
      if (Status s = (*writer)->Write(channels->can, stamp, stamp, std::span(payload).first(n));
          !s) {
        return s.error();
      }
      frame.reset();
      ++summary.can_messages;
    } else if (packet_ns <= truth_ns) {
      const std::uint64_t begin = packet == 0 ? 0 : (*index)[packet].offset_bytes;
      const std::uint64_t end =
          packet + 1 < index->size() ? (*index)[packet + 1].offset_bytes : bin_size;
      if (end < begin || end > bin_size) {
        return Error{folder + "/m10p.index: packet " + std::to_string(packet) +
                     " lies outside m10p.bin"};
      }
      bytes.resize(end - begin);
      bin.seekg(static_cast<std::streamoff>(begin));
      bin.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
      if (!bin) return Error{"cannot read " + bin_path};
      const auto stamp = static_cast<std::uint64_t>(std::max<std::int64_t>(packet_ns, 0));
      if (Status s = (*writer)->Write(channels->lidar, stamp, stamp, bytes); !s) return s.error();
      ++packet;
      ++summary.lidar_messages;
    } else {
      const std::string json = PoseInFrameJson(truth_ns, "world", truth[truth_next].pose);
      const auto stamp = static_cast<std::uint64_t>(std::max<std::int64_t>(truth_ns, 0));
      if (Status s = (*writer)->Write(
              channels->ground_truth, stamp, stamp,
              std::span(reinterpret_cast<const std::uint8_t*>(json.data()), json.size()));
          !s) {
        return s.error();
      }
      ++truth_next;
      ++summary.ground_truth_messages;
    }
  }
  if (Status s = (*writer)->Close(); !s) return s.error();
  summary.file_bytes = (*writer)->stats().file_bytes;
  return summary;
}

}  // namespace doa::mcap
