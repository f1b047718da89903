#include "sim/replay_reader.h"

#include <charconv>
#include <fstream>
#include <limits>
#include <optional>
#include <vector>

#include "drivers/can_odom/agilex_protocol.h"
#include "drivers/can_odom/candump_log.h"
#include "drivers/m10p/m10p_decoder.h"
#include "drivers/m10p/m10p_index.h"

namespace doa::sim {

Result<ReplayMeta> ReplayMeta::Read(const std::string& path) {
  std::ifstream file(path);
  if (!file) return Error{"cannot open " + path};
  ReplayMeta meta;
  meta.path_ = path;
  std::string line;
  int line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos || eq == 0) {
      return Error{path + ":" + std::to_string(line_number) + ": expected key=value"};
    }
    meta.values_[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return meta;
}

std::string ReplayMeta::Get(const std::string& key, const std::string& fallback) const {
  const auto it = values_.find(key);
  return it == values_.end() ? fallback : it->second;
}

Result<double> ReplayMeta::Number(const std::string& key, double fallback) const {
  const auto it = values_.find(key);
  if (it == values_.end()) return fallback;
  double value = 0.0;
  const std::string& text = it->second;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) {
    return Error{path_ + ": " + key + " is not a number: '" + text + "'"};
  }
  return value;
}

Result<bool> ReplayMeta::Flag(const std::string& key, bool fallback) const {
  const auto it = values_.find(key);
  if (it == values_.end()) return fallback;
  if (it->second == "true") return true;
  if (it->second == "false") return false;
  return Error{path_ + ": " + key + " must be true or false, got '" + it->second + "'"};
}

struct ReplayFolderReader::Impl {
  std::string dir;
  ReplayMeta meta;
  Pose2D mount;
  std::vector<m10p::PacketRecord> index;
  std::size_t next_packet = 0;
  std::uint64_t bin_size = 0;
  std::ifstream bin;
  std::vector<std::uint8_t> packet;
  std::optional<can_odom::CandumpFileReader> candump;
  std::optional<can_odom::CanFrame> next_frame;
  bool candump_done = false;
  std::optional<m10p::M10pDecoder> decoder;
  can_odom::AgilexV2Protocol protocol;
  std::optional<can_odom::WheelOdometryIntegrator> integrator;
  ScanOdometryJoiner joiner;
  bool finished = false;
  ReplayReaderStats counts;

  Status LoadNextFrame() {
    if (candump_done || next_frame) return Status::Ok();
    auto frame = candump->Next();
    if (!frame) return frame.error();
    if (!*frame) {
      candump_done = true;
      return Status::Ok();
    }
    next_frame = **frame;
    return Status::Ok();
  }

  Status FeedPacket() {
    const m10p::PacketRecord& record = index[next_packet];
    const std::uint64_t end =
        next_packet + 1 < index.size() ? index[next_packet + 1].offset_bytes : bin_size;
    if (end <= record.offset_bytes || end > bin_size) {
      return Error{dir + "/m10p.index: packet " + std::to_string(next_packet) +
                   " lies outside m10p.bin"};
    }
    packet.resize(end - record.offset_bytes);
    bin.seekg(static_cast<std::streamoff>(record.offset_bytes));
    bin.read(reinterpret_cast<char*>(packet.data()), static_cast<std::streamsize>(packet.size()));
    if (!bin) return Error{dir + "/m10p.bin: cannot read packet " + std::to_string(next_packet)};
    decoder->Feed(packet, record.stamp_ns, joiner);
    ++next_packet;
    ++counts.packets_fed;
    return Status::Ok();
  }

  void FeedFrame() {
    if (integrator->AddEvent(protocol.Decode(*next_frame)))
      joiner.AddOdometry(integrator->latest());
    next_frame.reset();
    ++counts.can_frames_fed;
  }

  // One step of the merge: CAN first on equal stamps, as the simulator does.
  Result<bool> Step() {
    if (Status s = LoadNextFrame(); !s) return s.error();
    const bool have_packet = next_packet < index.size();
    if (!have_packet && !next_frame) return false;
    if (next_frame && (!have_packet || next_frame->stamp_ns <= index[next_packet].stamp_ns)) {
      FeedFrame();
      return true;
    }
    if (Status s = FeedPacket(); !s) return s.error();
    return true;
  }
};

Result<std::unique_ptr<ReplayFolderReader>> ReplayFolderReader::Open(const std::string& dir) {
  auto impl = std::make_unique<Impl>();
  impl->dir = dir;
  auto meta = ReplayMeta::Read(dir + "/meta.txt");
  if (!meta) return Error{dir + ": not a replay folder: " + meta.error().message};
  impl->meta = std::move(*meta);
  const ReplayMeta& m = impl->meta;

  m10p::ScanAssemblerOptions decoder_options;
  auto clockwise = m.Flag("m10p_clockwise", decoder_options.geometry.clockwise);
  auto offset = m.Number("m10p_angle_offset_deg", decoder_options.geometry.angle_offset_deg);
  auto min_range =
      m.Number("m10p_min_range_m", static_cast<double>(decoder_options.geometry.min_range_m));
  auto max_range =
      m.Number("m10p_max_range_m", static_cast<double>(decoder_options.geometry.max_range_m));
  auto track = m.Number("odometry_track_width_m", 0.5);
  auto mount_x = m.Number("lidar_mount_x_m", 0.0);
  auto mount_y = m.Number("lidar_mount_y_m", 0.0);
  auto mount_yaw = m.Number("lidar_mount_yaw_rad", 0.0);
  for (const Status& s : {clockwise ? Status::Ok() : Status(clockwise.error()),
                          offset ? Status::Ok() : Status(offset.error()),
                          min_range ? Status::Ok() : Status(min_range.error()),
                          max_range ? Status::Ok() : Status(max_range.error()),
                          track ? Status::Ok() : Status(track.error()),
                          mount_x ? Status::Ok() : Status(mount_x.error()),
                          mount_y ? Status::Ok() : Status(mount_y.error()),
                          mount_yaw ? Status::Ok() : Status(mount_yaw.error())}) {
    if (!s) return s.error();
  }
  decoder_options.geometry.clockwise = *clockwise;
  decoder_options.geometry.angle_offset_deg = *offset;
  decoder_options.geometry.min_range_m = static_cast<float>(*min_range);
  decoder_options.geometry.max_range_m = static_cast<float>(*max_range);
  impl->decoder.emplace(decoder_options);
  can_odom::WheelOdometryOptions odometry_options;
  odometry_options.effective_track_width_m = *track;
  impl->integrator.emplace(odometry_options);
  impl->mount = {*mount_x, *mount_y, *mount_yaw};

  auto index = m10p::ReadM10pIndexFile(dir + "/m10p.index");
  if (!index) return index.error();
  impl->index = std::move(*index);
  impl->bin.open(dir + "/m10p.bin", std::ios::binary);
  if (!impl->bin) return Error{"cannot open " + dir + "/m10p.bin"};
  impl->bin.seekg(0, std::ios::end);
  impl->bin_size = static_cast<std::uint64_t>(impl->bin.tellg());
  auto candump = can_odom::CandumpFileReader::Open(dir + "/odom.candump");
  if (!candump) return candump.error();
  impl->candump.emplace(std::move(*candump));
  return std::unique_ptr<ReplayFolderReader>(new ReplayFolderReader(std::move(impl)));
}

ReplayFolderReader::ReplayFolderReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ReplayFolderReader::~ReplayFolderReader() = default;

Result<bool> ReplayFolderReader::Next(JoinedScan& out) {
  for (;;) {
    if (impl_->joiner.PopReady(out)) return true;
    if (impl_->finished) return false;
    auto stepped = impl_->Step();
    if (!stepped) return stepped.error();
    if (!*stepped) {
      impl_->finished = true;
      impl_->joiner.Finish();
    }
  }
}

const ReplayMeta& ReplayFolderReader::meta() const { return impl_->meta; }
Pose2D ReplayFolderReader::laser_mount() const { return impl_->mount; }

ReplayReaderStats ReplayFolderReader::stats() const {
  ReplayReaderStats s = impl_->counts;
  s.join = impl_->joiner.stats();
  s.assembler = impl_->decoder->assembler().stats();
  s.odometry = impl_->integrator->stats();
  return s;
}

}  // namespace doa::sim
