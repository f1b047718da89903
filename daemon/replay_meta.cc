#include "daemon/replay_meta.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <set>
#include <string>
#include <vector>

namespace doa::daemon {
namespace {

enum class Kind : std::uint8_t { kNumber, kInteger, kBool, kText };

struct MetaKey {
  std::string_view key;
  Kind kind;
  std::string_view config_key;  // dotted configuration key it sets ("" = informational)
  bool threshold = false;       // applied only with update_thresholds
};

// Every key of docs/replay-format.md, plus `truncated_by` (tests/board/hil.py).
constexpr MetaKey kKeys[] = {
    {"m10p_clockwise", Kind::kBool, "lidar.clockwise"},
    {"m10p_angle_offset_deg", Kind::kNumber, "lidar.angle_offset_deg"},
    {"m10p_min_range_m", Kind::kNumber, "lidar.min_range_m"},
    {"m10p_max_range_m", Kind::kNumber, "lidar.max_range_m"},
    {"lidar_mount_x_m", Kind::kNumber, "slam.laser.mount_x_m"},
    {"lidar_mount_y_m", Kind::kNumber, "slam.laser.mount_y_m"},
    {"lidar_mount_yaw_rad", Kind::kNumber, "slam.laser.mount_yaw_rad"},
    {"odometry_track_width_m", Kind::kNumber, "odometry.effective_track_width_m"},
    {"linear_update_m", Kind::kNumber, "slam.linear_update_m", true},
    {"angular_update_rad", Kind::kNumber, "slam.angular_update_rad", true},
    {"format_version", Kind::kInteger, ""},
    {"scenario", Kind::kText, ""},
    {"description", Kind::kText, ""},
    {"scenario_file", Kind::kText, ""},
    {"world_file", Kind::kText, ""},
    {"seed", Kind::kInteger, ""},
    {"duration_s", Kind::kNumber, ""},
    {"route_length_m", Kind::kNumber, ""},
    {"scans", Kind::kInteger, ""},
    {"degenerate_scans", Kind::kInteger, ""},
    {"lidar_packets", Kind::kInteger, ""},
    {"lidar_bytes", Kind::kInteger, ""},
    {"can_frames", Kind::kInteger, ""},
    {"ground_truth_samples", Kind::kInteger, ""},
    {"ground_truth_rate_hz", Kind::kNumber, ""},
    {"time_origin_ns", Kind::kInteger, ""},
    {"time_origin_s", Kind::kNumber, ""},
    {"start_pose_x_m", Kind::kNumber, ""},
    {"start_pose_y_m", Kind::kNumber, ""},
    {"start_pose_yaw_rad", Kind::kNumber, ""},
    {"m10p_rotation_hz", Kind::kNumber, ""},
    {"odometry_rate_hz", Kind::kNumber, ""},
    {"can_interface", Kind::kText, ""},
    {"label_eigen_ratio_threshold", Kind::kNumber, ""},
    {"label_min_returns", Kind::kInteger, ""},
    {"beam_step", Kind::kInteger, ""},
    {"truncated_by", Kind::kText, ""},
};

const MetaKey* Find(std::string_view key) {
  for (const MetaKey& k : kKeys) {
    if (k.key == key) return &k;
  }
  return nullptr;
}

}  // namespace

Status ApplyReplayMetaText(std::string_view text, const std::string& source, bool update_thresholds,
                           DaemonConfig& config) {
  // The applied values become a TOML document whose line N is meta.txt's line N (dotted keys),
  // checked by the configuration's own reader: its messages then name the right line.
  std::string toml;
  std::set<std::string, std::less<>> seen;
  std::vector<std::pair<std::string_view, std::string_view>> renames;
  int line_number = 0;
  while (!text.empty()) {
    ++line_number;
    const std::size_t end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto fail = [&](const std::string& what) {
      return Error{fmt::format("{}:{}: {}", source, line_number, what)};
    };
    if (line.empty() || line.front() == '#') {
      toml += '\n';
      continue;
    }
    const std::size_t equals = line.find('=');
    if (equals == std::string_view::npos || equals == 0) return fail("expected key=value");
    const std::string_view key = line.substr(0, equals);
    const std::string_view value = line.substr(equals + 1);
    const MetaKey* known = Find(key);
    if (known == nullptr) {
      return fail(fmt::format("unknown key {} (docs/replay-format.md lists the keys)", key));
    }
    if (!seen.insert(std::string(key)).second) return fail(fmt::format("{} given twice", key));
    std::string literal;
    switch (known->kind) {
      case Kind::kNumber: {
        double number = 0.0;
        const auto [at, error] = std::from_chars(value.data(), value.data() + value.size(), number);
        if (value.empty() || error != std::errc() || at != value.data() + value.size() ||
            !std::isfinite(number)) {
          return fail(fmt::format("{}={} is not a finite number", key, value));
        }
        literal = fmt::format("{}", number);
        break;
      }
      case Kind::kInteger: {
        std::int64_t number = 0;
        const auto [at, error] = std::from_chars(value.data(), value.data() + value.size(), number);
        if (value.empty() || error != std::errc() || at != value.data() + value.size()) {
          return fail(fmt::format("{}={} is not an integer", key, value));
        }
        break;
      }
      case Kind::kBool:
        if (value != "true" && value != "false") {
          return fail(fmt::format("{} must be true or false, not \"{}\"", key, value));
        }
        literal = std::string(value);
        break;
      case Kind::kText:
        break;
    }
    if (known->config_key.empty() || (known->threshold && !update_thresholds)) {
      toml += '\n';
      continue;
    }
    toml += fmt::format("{} = {}\n", known->config_key, literal);
    renames.emplace_back(known->config_key, known->key);
  }
  Status status = OverlayConfig(toml, source, config);
  if (status.ok()) return status;
  // Name the meta.txt key beside the configuration key it sets.
  std::string message = status.error().message;
  for (const auto& [config_key, meta_key] : renames) {
    const std::size_t at = message.find(config_key);
    if (at != std::string::npos) {
      message.replace(at, config_key.size(), fmt::format("{} ({})", meta_key, config_key));
      break;
    }
  }
  return Error{message};
}

}  // namespace doa::daemon
