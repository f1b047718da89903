#include "tools/carmen/carmen_reader.h"

#include <fmt/format.h>
#include <zlib.h>

#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <vector>

namespace doa::carmen {

namespace {

// Splits on spaces/tabs without allocating: returns the next token, empty at the end.
std::string_view NextToken(std::string_view& rest) {
  std::size_t i = 0;
  while (i < rest.size() && (rest[i] == ' ' || rest[i] == '\t')) ++i;
  std::size_t j = i;
  while (j < rest.size() && rest[j] != ' ' && rest[j] != '\t') ++j;
  const std::string_view token = rest.substr(i, j - i);
  rest.remove_prefix(j);
  return token;
}

bool ToDouble(std::string_view token, double& value) {
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, value);
  return ec == std::errc() && ptr == end && std::isfinite(value);
}

class Fields {
 public:
  Fields(std::string_view rest, std::string_view kind) : rest_(rest), kind_(kind) {}
  Status Number(const char* name, double& value) {
    const std::string_view token = NextToken(rest_);
    if (token.empty()) return Error{fmt::format("{}: missing field {}", kind_, name)};
    if (!ToDouble(token, value)) {
      return Error{fmt::format("{}: field {} is not a number: '{}'", kind_, name, token)};
    }
    return Status::Ok();
  }
  Status Count(const char* name, std::uint32_t max, std::uint32_t& value) {
    double v = 0.0;
    if (Status s = Number(name, v); !s.ok()) return s;
    if (v < 0 || v > max || v != std::floor(v)) {
      return Error{
          fmt::format("{}: {} must be an integer in [0, {}] (got {})", kind_, name, max, v)};
    }
    value = static_cast<std::uint32_t>(v);
    return Status::Ok();
  }
  Status Stamp(std::int64_t& stamp_ns) {
    const std::string_view token = NextToken(rest_);
    auto parsed = ParseStampNs(token);
    if (!parsed.ok())
      return Error{fmt::format("{}: ipc_timestamp: {}", kind_, parsed.error().message)};
    stamp_ns = parsed.value();
    return Status::Ok();
  }
  Status Pose(const char* name, Pose2D& pose) {
    for (double* v : {&pose.x_m, &pose.y_m, &pose.yaw_rad}) {
      if (Status s = Number(name, *v); !s.ok()) return s;
    }
    pose.yaw_rad = NormalizeAngleRad(pose.yaw_rad);
    return Status::Ok();
  }
  std::string_view kind() const { return kind_; }

 private:
  std::string_view rest_;
  std::string_view kind_;
};

Status ReadRanges(Fields& f, std::uint32_t n, double start_rad, double step_rad,
                  const ReaderOptions& options, LaserScan& scan) {
  scan.Clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    double r = 0.0;
    if (Status s = f.Number("range", r); !s.ok()) {
      return Error{fmt::format("{} (beam {} of {})", s.error().message, i, n)};
    }
    float range = static_cast<float>(r);
    if (r >= options.no_return_range_m) {
      range = kNoReturnRange;
    } else if (r <= 0.0) {
      range = kInvalidRange;
    }
    (void)scan.PushBeam(static_cast<float>(start_rad + step_rad * static_cast<double>(i)), range);
  }
  return Status::Ok();
}

}  // namespace

Result<std::int64_t> ParseStampNs(std::string_view text) {
  if (text.empty()) return Error{"missing"};
  const std::size_t dot = text.find('.');
  const std::string_view whole = text.substr(0, dot);
  const std::string_view frac =
      dot == std::string_view::npos ? std::string_view{} : text.substr(dot + 1);
  std::int64_t seconds = 0;
  auto [p1, e1] = std::from_chars(whole.data(), whole.data() + whole.size(), seconds);
  if (e1 != std::errc() || p1 != whole.data() + whole.size() || whole.empty() || seconds < 0 ||
      seconds > 9'000'000'000LL) {
    return Error{fmt::format("not a time stamp: '{}'", text)};
  }
  std::int64_t ns = 0;
  int digits = 0;
  for (const char c : frac) {
    if (c < '0' || c > '9') return Error{fmt::format("not a time stamp: '{}'", text)};
    if (digits < 9) {
      ns = ns * 10 + (c - '0');
      ++digits;
    }
  }
  for (; digits < 9; ++digits) ns *= 10;
  return seconds * 1'000'000'000LL + ns;
}

Status ParseLaserLine(std::string_view line, const ReaderOptions& options, LaserReading& out) {
  std::string_view rest = line;
  const std::string_view kind = NextToken(rest);
  Fields f(rest, kind);
  std::uint32_t n = 0;
  std::int64_t stamp_ns = 0;
  if (kind == "FLASER") {
    if (Status s = f.Count("num_readings", LaserScan::kMaxBeams, n); !s.ok()) return s;
    if (n == 0) return Error{"FLASER: num_readings is 0"};
    const double step = std::numbers::pi / static_cast<double>(n);
    if (Status s = ReadRanges(f, n, -std::numbers::pi / 2.0, step, options, out.scan); !s.ok()) {
      return s;
    }
    if (Status s = f.Pose("x y theta", out.laser_pose); !s.ok()) return s;
    if (Status s = f.Pose("odom_x odom_y odom_theta", out.odometry); !s.ok()) return s;
    if (Status s = f.Stamp(stamp_ns); !s.ok()) return s;
  } else if (kind == "ROBOTLASER1") {
    double ignored = 0.0, start = 0.0, fov = 0.0, resolution = 0.0, max_range = 0.0;
    if (Status s = f.Number("laser_type", ignored); !s.ok()) return s;
    if (Status s = f.Number("start_angle", start); !s.ok()) return s;
    if (Status s = f.Number("field_of_view", fov); !s.ok()) return s;
    if (Status s = f.Number("angular_resolution", resolution); !s.ok()) return s;
    if (Status s = f.Number("maximum_range", max_range); !s.ok()) return s;
    if (Status s = f.Number("accuracy", ignored); !s.ok()) return s;
    if (Status s = f.Number("remission_mode", ignored); !s.ok()) return s;
    if (Status s = f.Count("num_readings", LaserScan::kMaxBeams, n); !s.ok()) return s;
    ReaderOptions robot_options = options;
    if (max_range > 0.0)
      robot_options.no_return_range_m = std::min(options.no_return_range_m, max_range);
    if (Status s = ReadRanges(f, n, start, resolution, robot_options, out.scan); !s.ok()) return s;
    std::uint32_t remissions = 0;
    if (Status s = f.Count("num_remissions", 1U << 16, remissions); !s.ok()) return s;
    for (std::uint32_t i = 0; i < remissions; ++i) {
      if (Status s = f.Number("remission", ignored); !s.ok()) return s;
    }
    if (Status s = f.Pose("laser_pose", out.laser_pose); !s.ok()) return s;
    if (Status s = f.Pose("robot_pose", out.odometry); !s.ok()) return s;
    for (const char* name :
         {"laser_tv", "laser_rv", "forward_safety_dist", "side_safety_dist", "turn_axis"}) {
      if (Status s = f.Number(name, ignored); !s.ok()) return s;
    }
    if (Status s = f.Stamp(stamp_ns); !s.ok()) return s;
  } else {
    return Error{fmt::format("not a laser line: '{}'", kind)};
  }
  out.scan.first_stamp_ns = stamp_ns;
  out.scan.last_stamp_ns = stamp_ns;
  out.scan.min_range_m = 0.0F;
  out.scan.max_range_m = options.max_range_m;
  return Status::Ok();
}

struct CarmenReader::State {
  gzFile file = nullptr;
  std::string path;
  ReaderOptions options;
  ReaderStats stats;
  std::vector<char> buffer = std::vector<char>(1 << 20);
  std::int64_t last_stamp_ns = 0;
  ~State() {
    if (file != nullptr) gzclose(file);
  }
};

CarmenReader::CarmenReader(std::unique_ptr<State> state) : state_(std::move(state)) {}
CarmenReader::~CarmenReader() = default;
CarmenReader::CarmenReader(CarmenReader&&) noexcept = default;
CarmenReader& CarmenReader::operator=(CarmenReader&&) noexcept = default;

Result<CarmenReader> CarmenReader::Open(const std::string& path, const ReaderOptions& options) {
  auto state = std::make_unique<State>();
  // gzopen reads plain text files transparently, so one path serves .clf and .clf.gz.
  state->file = gzopen(path.c_str(), "rb");
  if (state->file == nullptr) return Error{fmt::format("{}: cannot open", path)};
  gzbuffer(state->file, 1 << 17);
  state->path = path;
  state->options = options;
  return CarmenReader(std::move(state));
}

const ReaderStats& CarmenReader::stats() const { return state_->stats; }

Result<bool> CarmenReader::Next(LaserReading& out) {
  State& s = *state_;
  for (;;) {
    char* got = gzgets(s.file, s.buffer.data(), static_cast<int>(s.buffer.size()));
    if (got == nullptr) {
      int code = Z_OK;
      const char* message = gzerror(s.file, &code);
      if (code != Z_OK && code != Z_STREAM_END) {
        return Error{
            fmt::format("{}: after line {}: read error: {}", s.path, s.stats.lines, message)};
      }
      return false;
    }
    ++s.stats.lines;
    std::string_view line(got);
    if (line.empty() || line.back() != '\n') {
      if (line.size() + 1 >= s.buffer.size()) {
        return Error{fmt::format("{}:{}: line longer than {} bytes", s.path, s.stats.lines,
                                 s.buffer.size())};
      }
    }
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
    std::string_view rest = line;
    const std::string_view kind = NextToken(rest);
    if (kind == "FLASER" || kind == "ROBOTLASER1") {
      if (Status st = ParseLaserLine(line, s.options, out); !st.ok()) {
        return Error{fmt::format("{}:{}: {}", s.path, s.stats.lines, st.error().message)};
      }
      out.line = s.stats.lines;
      if (s.stats.laser_readings > 0 && out.scan.first_stamp_ns < s.last_stamp_ns) {
        ++s.stats.stamps_backwards;
      }
      s.last_stamp_ns = out.scan.first_stamp_ns;
      ++s.stats.laser_readings;
      return true;
    }
    if (kind == "ODOM") {
      Fields f(rest, kind);
      Pose2D pose;
      double v = 0.0;
      std::int64_t stamp = 0;
      Status st = f.Pose("x y theta", pose);
      for (const char* name : {"tv", "rv", "accel"}) {
        if (st.ok()) st = f.Number(name, v);
      }
      if (st.ok()) st = f.Stamp(stamp);
      if (!st.ok())
        return Error{fmt::format("{}:{}: {}", s.path, s.stats.lines, st.error().message)};
      ++s.stats.odometry_lines;
      continue;
    }
    ++s.stats.other_lines;
  }
}

}  // namespace doa::carmen
