#include "mcap/foxglove_json.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <vector>

namespace doa::mcap {

std::span<const EmbeddedFile> EmbeddedSchemaFiles();  // generated (CMakeLists.txt)

namespace {

using nlohmann::json;

json Time(std::int64_t stamp_ns) {
  const std::int64_t clamped = std::max<std::int64_t>(stamp_ns, 0);
  return {{"sec", clamped / 1'000'000'000}, {"nsec", clamped % 1'000'000'000}};
}

double Finite(double value) { return std::isfinite(value) ? value : 0.0; }

json Position(const Pose2D& pose) {
  return {{"x", Finite(pose.x_m)}, {"y", Finite(pose.y_m)}, {"z", 0.0}};
}

json Orientation(double yaw_rad) {
  const double half = Finite(yaw_rad) / 2.0;
  return {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(half)}, {"w", std::cos(half)}};
}

json PoseJson(const Pose2D& pose) {
  return {{"position", Position(pose)}, {"orientation", Orientation(pose.yaw_rad)}};
}

}  // namespace

std::span<const EmbeddedFile> SchemaFiles() { return EmbeddedSchemaFiles(); }

std::string_view SchemaText(std::string_view schema_name) {
  for (const EmbeddedFile& file : EmbeddedSchemaFiles()) {
    if (file.name.size() == schema_name.size() + 5 && file.name.starts_with(schema_name) &&
        file.name.ends_with(".json")) {
      return file.data;
    }
  }
  return {};
}

std::string PoseInFrameJson(std::int64_t stamp_ns, std::string_view frame, const Pose2D& pose) {
  return json{{"timestamp", Time(stamp_ns)}, {"frame_id", frame}, {"pose", PoseJson(pose)}}.dump();
}

std::string FrameTransformJson(std::int64_t stamp_ns, std::string_view parent,
                               std::string_view child, const Pose2D& pose) {
  return json{{"timestamp", Time(stamp_ns)},
              {"parent_frame_id", parent},
              {"child_frame_id", child},
              {"translation", Position(pose)},
              {"rotation", Orientation(pose.yaw_rad)}}
      .dump();
}

std::string PosesInFrameJson(std::int64_t stamp_ns, std::string_view frame,
                             std::span<const Pose2D> poses) {
  json list = json::array();
  for (const Pose2D& pose : poses) list.push_back(PoseJson(pose));
  return json{{"timestamp", Time(stamp_ns)}, {"frame_id", frame}, {"poses", std::move(list)}}
      .dump();
}

std::string LaserScanJson(std::int64_t stamp_ns, std::string_view frame, const Pose2D& sensor_pose,
                          const LaserScan& scan, int bins) {
  bins = std::max(bins, 1);
  const double step = 2.0 * std::numbers::pi / bins;
  std::vector<float> ranges(static_cast<std::size_t>(bins), 0.0F);
  std::vector<float> offsets(static_cast<std::size_t>(bins), 1e9F);  // |beam − bin centre|
  const std::uint32_t count =
      std::min<std::uint32_t>(scan.beam_count, static_cast<std::uint32_t>(LaserScan::kMaxBeams));
  for (std::uint32_t i = 0; i < count; ++i) {
    const float range = scan.range_m[i];
    if (!std::isfinite(range) || range <= 0.0F) continue;
    const double angle = NormalizeAngleRad(static_cast<double>(scan.angle_rad[i]));
    const double position = (angle + std::numbers::pi) / step;
    auto bin = static_cast<int>(std::lround(position));
    const auto offset = static_cast<float>(std::abs(position - bin));
    bin = ((bin % bins) + bins) % bins;
    auto& best = offsets[static_cast<std::size_t>(bin)];
    if (offset < best) {
      best = offset;
      ranges[static_cast<std::size_t>(bin)] = range;
    }
  }
  return json{{"timestamp", Time(stamp_ns)},
              {"frame_id", frame},
              {"pose", PoseJson(sensor_pose)},
              {"start_angle", -std::numbers::pi},
              {"end_angle", -std::numbers::pi + step * (bins - 1)},
              {"ranges", ranges},
              {"intensities", json::array()}}
      .dump();
}

std::string LogJson(std::int64_t stamp_ns, LogLevel level, std::string_view message,
                    std::string_view name) {
  return json{{"timestamp", Time(stamp_ns)},
              {"level", static_cast<int>(level)},
              {"message", message},
              {"name", name},
              {"file", ""},
              {"line", 0}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string DegeneracyFactorJson(std::int64_t stamp_ns, double factor, double neff, bool updated,
                                 std::uint64_t updates) {
  return json{{"timestamp", Time(stamp_ns)},
              {"factor", std::clamp(Finite(factor), 0.0, 1.0)},
              {"neff", std::max(Finite(neff), 0.0)},
              {"updated", updated},
              {"updates", updates}}
      .dump();
}

std::string Base64(std::span<const std::uint8_t> bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t n =
        (std::uint32_t{bytes[i]} << 16) | (std::uint32_t{bytes[i + 1]} << 8) | bytes[i + 2];
    out.push_back(kAlphabet[(n >> 18) & 63]);
    out.push_back(kAlphabet[(n >> 12) & 63]);
    out.push_back(kAlphabet[(n >> 6) & 63]);
    out.push_back(kAlphabet[n & 63]);
  }
  if (i + 1 == bytes.size()) {
    const std::uint32_t n = std::uint32_t{bytes[i]} << 16;
    out.push_back(kAlphabet[(n >> 18) & 63]);
    out.push_back(kAlphabet[(n >> 12) & 63]);
    out.append("==");
  } else if (i + 2 == bytes.size()) {
    const std::uint32_t n = (std::uint32_t{bytes[i]} << 16) | (std::uint32_t{bytes[i + 1]} << 8);
    out.push_back(kAlphabet[(n >> 18) & 63]);
    out.push_back(kAlphabet[(n >> 12) & 63]);
    out.push_back(kAlphabet[(n >> 6) & 63]);
    out.push_back('=');
  }
  return out;
}

}  // namespace doa::mcap
