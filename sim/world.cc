#include "sim/world.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string_view>

namespace doa::sim {
namespace {

constexpr double kMinSegmentLength_m = 1e-6;
constexpr std::uintmax_t kMaxWorldFileBytes = 64u << 20;

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

bool ParseNumber(std::string_view word, double& value) {
  const char* end = word.data() + word.size();
  const auto [ptr, ec] = std::from_chars(word.data(), end, value);
  return ec == std::errc() && ptr == end && std::isfinite(value);
}

// The parser of one file: keeps the location so every message names file and line.
class WorldParser {
 public:
  explicit WorldParser(const std::string& source_name) : source_name_(source_name) {}

  Status ParseLine(std::string_view line, int line_number) {
    line_number_ = line_number;
    if (const auto hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    const std::vector<std::string_view> words = SplitWords(line);
    if (words.empty()) return Status::Ok();
    const std::string_view keyword = words.front();
    std::vector<double> numbers;
    for (std::size_t i = 1; i < words.size(); ++i) {
      double value = 0.0;
      if (!ParseNumber(words[i], value)) {
        return Fail("'" + std::string(words[i]) + "' is not a finite number (argument " +
                    std::to_string(i) + " of '" + std::string(keyword) + "')");
      }
      numbers.push_back(value);
    }
    if (keyword == "wall") return AddWall(numbers);
    if (keyword == "polyline") return AddChain(numbers, /*closed=*/false);
    if (keyword == "polygon") return AddChain(numbers, /*closed=*/true);
    if (keyword == "box") return AddBox(numbers);
    if (keyword == "circle") return AddCircle(numbers);
    return Fail("unknown element '" + std::string(keyword) +
                "' (expected wall, polyline, polygon, box or circle)");
  }

  World Take() { return std::move(world_); }

 private:
  Status Fail(const std::string& what) const {
    return Error{source_name_ + ":" + std::to_string(line_number_) + ": " + what};
  }

  Status AddSegment(Vec2 a, Vec2 b) {
    if (std::hypot(b.x - a.x, b.y - a.y) < kMinSegmentLength_m) {
      return Fail("zero-length wall at (" + std::to_string(a.x) + ", " + std::to_string(a.y) + ")");
    }
    world_.segments.push_back({a, b});
    return Status::Ok();
  }

  Status AddWall(const std::vector<double>& n) {
    if (n.size() != 4) return Fail(Count("wall", "4 numbers: x1 y1 x2 y2", n.size()));
    return AddSegment({n[0], n[1]}, {n[2], n[3]});
  }

  Status AddChain(const std::vector<double>& n, bool closed) {
    const std::size_t min_points = closed ? 3 : 2;
    const char* name = closed ? "polygon" : "polyline";
    if (n.size() % 2 != 0 || n.size() < 2 * min_points) {
      return Fail(Count(name,
                        closed ? "x y pairs, at least 3 points" : "x y pairs, at least 2 points",
                        n.size()));
    }
    const std::size_t points = n.size() / 2;
    for (std::size_t i = 0; i + 1 < points; ++i) {
      if (Status s = AddSegment({n[2 * i], n[2 * i + 1]}, {n[2 * i + 2], n[2 * i + 3]}); !s)
        return s;
    }
    if (closed) return AddSegment({n[2 * points - 2], n[2 * points - 1]}, {n[0], n[1]});
    return Status::Ok();
  }

  Status AddBox(const std::vector<double>& n) {
    if (n.size() != 4 && n.size() != 5) {
      return Fail(Count("box", "4 or 5 numbers: cx cy width height [yaw_deg]", n.size()));
    }
    if (n[2] <= 0.0 || n[3] <= 0.0) return Fail("box width and height must be > 0");
    const double yaw_rad = n.size() == 5 ? n[4] * std::numbers::pi / 180.0 : 0.0;
    const double c = std::cos(yaw_rad);
    const double s = std::sin(yaw_rad);
    const double hx = 0.5 * n[2];
    const double hy = 0.5 * n[3];
    const Vec2 corner_offsets[4] = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
    Vec2 corners[4];
    for (int i = 0; i < 4; ++i) {
      const Vec2 o = corner_offsets[i];
      corners[i] = {n[0] + c * o.x - s * o.y, n[1] + s * o.x + c * o.y};
    }
    for (int i = 0; i < 4; ++i) {
      if (Status st = AddSegment(corners[i], corners[(i + 1) % 4]); !st) return st;
    }
    return Status::Ok();
  }

  Status AddCircle(const std::vector<double>& n) {
    if (n.size() != 3) return Fail(Count("circle", "3 numbers: cx cy radius", n.size()));
    if (n[2] <= 0.0) return Fail("circle radius must be > 0");
    world_.circles.push_back({{n[0], n[1]}, n[2]});
    return Status::Ok();
  }

  static std::string Count(const char* keyword, const char* expected, std::size_t got) {
    return std::string("'") + keyword + "' needs " + expected + ", got " + std::to_string(got);
  }

  const std::string& source_name_;
  int line_number_ = 0;
  World world_;
};

}  // namespace

Bounds World::ComputeBounds() const {
  if (segments.empty() && circles.empty()) return {};
  Bounds b{{1e300, 1e300}, {-1e300, -1e300}};
  auto grow = [&b](Vec2 p) {
    b.min = {std::min(b.min.x, p.x), std::min(b.min.y, p.y)};
    b.max = {std::max(b.max.x, p.x), std::max(b.max.y, p.y)};
  };
  for (const Segment& s : segments) {
    grow(s.a);
    grow(s.b);
  }
  for (const Circle& c : circles) {
    grow({c.center.x - c.radius_m, c.center.y - c.radius_m});
    grow({c.center.x + c.radius_m, c.center.y + c.radius_m});
  }
  return b;
}

Result<World> ParseWorld(const std::string& text, const std::string& source_name) {
  WorldParser parser(source_name);
  std::istringstream stream(text);
  std::string line;
  int line_number = 0;
  while (std::getline(stream, line)) {
    ++line_number;
    if (Status s = parser.ParseLine(line, line_number); !s) return s.error();
  }
  World world = parser.Take();
  if (world.segments.empty() && world.circles.empty()) {
    return Error{source_name + ": the world has no walls or circles"};
  }
  return world;
}

Result<World> LoadWorldFile(const std::string& path) {
  // A regular file of sane size: a device or a FIFO named by mistake must not hang the loader.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return Error{"cannot open world file " + path};
  if (std::filesystem::file_size(path, ec) > kMaxWorldFileBytes) {
    return Error{path + ": larger than " + std::to_string(kMaxWorldFileBytes >> 20) + " MiB"};
  }
  std::ifstream file(path);
  if (!file) return Error{"cannot open world file " + path};
  std::stringstream buffer;
  buffer << file.rdbuf();
  return ParseWorld(buffer.str(), path);
}

}  // namespace doa::sim
