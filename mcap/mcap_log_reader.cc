#include "mcap/mcap_log_reader.h"

#include <charconv>
#include <limits>
#include <optional>
#include <vector>

#include "drivers/can_odom/agilex_protocol.h"
#include "drivers/can_odom/wheel_odometry.h"
#include "drivers/m10p/m10p_decoder.h"
#include "mcap/mcap_reader.h"
#include "mcap/robot_log.h"

namespace doa::mcap {
namespace {

Status Number(const StringMap& meta, const std::string& path, const std::string& key,
              double& value) {
  const auto it = meta.find(key);
  if (it == meta.end()) return Status::Ok();
  const std::string& text = it->second;
  double parsed = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), parsed);
  if (error != std::errc() || end != text.data() + text.size()) {
    return Error{path + ": doa.replay_meta " + key + " is not a number: '" + text + "'"};
  }
  value = parsed;
  return Status::Ok();
}

// One topic read ahead by one message.
struct TopicCursor {
  std::unique_ptr<McapReader> reader;
  bool have = false;
  std::int64_t stamp_ns = 0;
  std::vector<std::uint8_t> data;

  Status Advance() {
    have = false;
    MessageView message;
    Result<bool> next = reader->Next(message);
    if (!next.ok()) return next.error();
    if (!*next) return Status::Ok();
    data.assign(message.data.begin(), message.data.end());
    stamp_ns = static_cast<std::int64_t>(message.log_time_ns);
    have = true;
    return Status::Ok();
  }
};

Result<TopicCursor> OpenTopic(const std::string& path, std::string_view topic) {
  ReaderOptions options;
  options.topics = {std::string(topic)};
  auto reader = McapReader::Open(path, options);
  if (!reader.ok()) return reader.error();
  TopicCursor cursor;
  cursor.reader = std::move(*reader);
  if (Status s = cursor.Advance(); !s) return s.error();
  return cursor;
}

}  // namespace

struct McapLogReader::Impl {
  std::string path;
  StringMap meta;
  Pose2D mount;
  TopicCursor lidar;
  TopicCursor can;
  std::optional<m10p::M10pDecoder> decoder;
  can_odom::AgilexV2Protocol protocol;
  std::optional<can_odom::WheelOdometryIntegrator> integrator;
  sim::ScanOdometryJoiner joiner;
  bool finished = false;

  Result<bool> Step() {
    constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
    const std::int64_t lidar_ns = lidar.have ? lidar.stamp_ns : kNever;
    const std::int64_t can_ns = can.have ? can.stamp_ns : kNever;
    if (!lidar.have && !can.have) return false;
    if (can.have && can_ns <= lidar_ns) {
      Result<can_odom::CanFrame> frame = DecodeCanFrame(can.data, can.stamp_ns);
      if (frame.ok() && integrator->AddEvent(protocol.Decode(*frame))) {
        joiner.AddOdometry(integrator->latest());
      }
      if (Status s = can.Advance(); !s) return s.error();
      return true;
    }
    decoder->Feed(lidar.data, lidar.stamp_ns, joiner);
    if (Status s = lidar.Advance(); !s) return s.error();
    return true;
  }
};

McapLogReader::McapLogReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
McapLogReader::~McapLogReader() = default;

Result<std::unique_ptr<McapLogReader>> McapLogReader::Open(const std::string& path) {
  auto meta = ReadReplayMeta(path);
  if (!meta.ok()) return meta.error();
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->meta = std::move(*meta);
  const StringMap& m = impl->meta;

  m10p::ScanAssemblerOptions decoder_options;
  double offset = decoder_options.geometry.angle_offset_deg;
  double min_range = static_cast<double>(decoder_options.geometry.min_range_m);
  double max_range = static_cast<double>(decoder_options.geometry.max_range_m);
  double track = 0.5;
  double mount_x = 0.0;
  double mount_y = 0.0;
  double mount_yaw = 0.0;
  for (const auto& [key, value] :
       {std::pair<const char*, double*>{"m10p_angle_offset_deg", &offset},
        {"m10p_min_range_m", &min_range},
        {"m10p_max_range_m", &max_range},
        {"odometry_track_width_m", &track},
        {"lidar_mount_x_m", &mount_x},
        {"lidar_mount_y_m", &mount_y},
        {"lidar_mount_yaw_rad", &mount_yaw}}) {
    if (Status s = Number(m, path, key, *value); !s) return s.error();
  }
  if (const auto it = m.find("m10p_clockwise"); it != m.end()) {
    if (it->second != "true" && it->second != "false") {
      return Error{path + ": doa.replay_meta m10p_clockwise must be true or false"};
    }
    decoder_options.geometry.clockwise = it->second == "true";
  }
  decoder_options.geometry.angle_offset_deg = offset;
  decoder_options.geometry.min_range_m = static_cast<float>(min_range);
  decoder_options.geometry.max_range_m = static_cast<float>(max_range);
  impl->decoder.emplace(decoder_options);
  can_odom::WheelOdometryOptions odometry_options;
  odometry_options.effective_track_width_m = track;
  impl->integrator.emplace(odometry_options);
  impl->mount = {mount_x, mount_y, mount_yaw};

  auto lidar = OpenTopic(path, kLidarTopic);
  if (!lidar.ok()) return lidar.error();
  impl->lidar = std::move(*lidar);
  auto can = OpenTopic(path, kCanTopic);
  if (!can.ok()) return can.error();
  impl->can = std::move(*can);
  return std::unique_ptr<McapLogReader>(new McapLogReader(std::move(impl)));
}

Result<bool> McapLogReader::Next(sim::JoinedScan& out) {
  for (;;) {
    if (impl_->joiner.PopReady(out)) return true;
    if (impl_->finished) return false;
    Result<bool> stepped = impl_->Step();
    if (!stepped.ok()) return stepped.error();
    if (!*stepped) {
      impl_->finished = true;
      impl_->joiner.Finish();
    }
  }
}

Pose2D McapLogReader::laser_mount() const { return impl_->mount; }
const StringMap& McapLogReader::meta() const { return impl_->meta; }

std::string McapLogReader::end_note() const {
  for (const TopicCursor* cursor : {&impl_->lidar, &impl_->can}) {
    if (cursor->reader->truncated()) return cursor->reader->end_note();
  }
  return {};
}

}  // namespace doa::mcap
