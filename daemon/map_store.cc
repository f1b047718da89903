#include "daemon/map_store.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/atomic_file.h"

namespace doa::daemon {
namespace {

namespace fs = std::filesystem;

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return text;
}

bool ParseDouble(std::string_view text, double& value) {
  text = Trim(text);
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

// The generation number of "NAME-<digits>.pgm", or -1.
std::int64_t GenerationOf(std::string_view file, std::string_view name) {
  if (file.size() <= name.size() + 5 || file.substr(0, name.size()) != name ||
      file[name.size()] != '-' || !file.ends_with(".pgm")) {
    return -1;
  }
  const std::string_view digits = file.substr(name.size() + 1, file.size() - name.size() - 5);
  std::int64_t generation = 0;
  const auto [end, error] =
      std::from_chars(digits.data(), digits.data() + digits.size(), generation);
  if (error != std::errc() || end != digits.data() + digits.size()) return -1;
  return generation;
}

// The `image:` entry of a map YAML, or "" when the file is missing or has none.
std::string ImageEntry(const std::string& yaml_path) {
  std::ifstream file(yaml_path);
  std::string line;
  while (std::getline(file, line)) {
    const std::string_view view = Trim(line);
    if (view.starts_with("image:")) return std::string(Trim(view.substr(6)));
  }
  return "";
}

std::string GenerationFile(const std::string& name, std::uint64_t generation) {
  return fmt::format("{}-{:06d}.pgm", name, generation);
}

}  // namespace

MapStore::MapStore(std::string directory, std::string name, std::uint64_t generation)
    : directory_(std::move(directory)),
      name_(std::move(name)),
      yaml_path_((fs::path(directory_) / (name_ + ".yaml")).string()),
      generation_(generation) {}

Result<MapStore> MapStore::Open(const std::string& directory, const std::string& name) {
  std::error_code error;
  fs::create_directories(directory, error);
  if (error || !fs::is_directory(directory)) {
    return Error{fmt::format("cannot use map directory {}: {}", directory, error.message())};
  }
  const std::string yaml_path = (fs::path(directory) / (name + ".yaml")).string();
  const std::string current = ImageEntry(yaml_path);
  std::int64_t largest = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(directory, error)) {
    const std::string file = entry.path().filename().string();
    const std::int64_t generation = GenerationOf(file, name);
    if (generation >= 0) {
      largest = std::max(largest, generation);
      if (file != current) fs::remove(entry.path(), error);  // orphan of an interrupted save
    } else if (file.starts_with(name) && file.find(".tmp.") != std::string::npos) {
      fs::remove(entry.path(), error);  // temp file of a killed WriteFileAtomically
    }
  }
  return MapStore(directory, name, static_cast<std::uint64_t>(largest));
}

Result<std::string> MapStore::Save(const slam::MapImage& image) {
  const std::string previous = ImageEntry(yaml_path_);
  const std::string image_file = GenerationFile(name_, generation_ + 1);
  if (Status s =
          WriteFileAtomically((fs::path(directory_) / image_file).string(), slam::EncodePgm(image));
      !s) {
    return s.error();
  }
  if (Status s = WriteFileAtomically(yaml_path_, slam::MapYaml(image, image_file)); !s) {
    return s.error();
  }
  ++generation_;
  if (!previous.empty() && previous != image_file && previous.find('/') == std::string::npos) {
    std::error_code error;
    fs::remove(fs::path(directory_) / previous, error);
  }
  return yaml_path_;
}

Result<std::string> SaveMapPair(const std::string& path, const slam::MapImage& image) {
  std::string stem = path;
  if (stem.ends_with(".yaml")) stem.resize(stem.size() - 5);
  if (stem.empty()) return Error{"save-map: empty path"};
  const std::string pgm_path = stem + ".pgm";
  const std::string yaml_path = stem + ".yaml";
  if (Status s = WriteFileAtomically(pgm_path, slam::EncodePgm(image)); !s) return s.error();
  if (Status s = WriteFileAtomically(yaml_path,
                                     slam::MapYaml(image, fs::path(pgm_path).filename().string()));
      !s) {
    return s.error();
  }
  return yaml_path;
}

Result<std::string> ResolveSaveMapPath(const std::string& state_dir, const std::string& path) {
  const fs::path base = fs::path(state_dir).lexically_normal();
  fs::path relative = fs::path(path).lexically_normal();
  if (relative.is_absolute()) {
    const fs::path inside = relative.lexically_relative(base);
    if (inside.empty() || *inside.begin() == "..") {
      return Error{"save-map: " + path + " is outside the state directory " + state_dir};
    }
    relative = inside;
  }
  std::string stem = relative.string();
  if (stem.ends_with(".yaml")) stem.resize(stem.size() - 5);
  relative = fs::path(stem);
  if (stem.empty() || !relative.has_filename()) return Error{"save-map: empty map name"};
  for (const fs::path& part : relative) {
    const std::string name = part.string();
    const bool plain = !name.empty() && name.front() != '.' && name.size() <= 64 &&
                       std::all_of(name.begin(), name.end(), [](char c) {
                         return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' ||
                                c == '-' || c == '.';
                       });
    if (!plain) {
      return Error{"save-map: \"" + name +
                   "\" is not a plain name (letters, digits, _ - ., not starting with '.')"};
    }
  }
  // Every directory on the way must be a real directory (no symlink out of the state dir).
  fs::path at = base;
  for (const fs::path& part : relative.parent_path()) {
    at /= part;
    std::error_code error;
    const fs::file_status status = fs::symlink_status(at, error);
    if (error || !fs::is_directory(status)) {
      return Error{"save-map: " + at.string() + " is not a directory in the state directory"};
    }
  }
  return (base / relative).string();
}

Result<MapYamlFields> ParseMapYaml(std::string_view text, const std::string& source) {
  MapYamlFields fields;
  double origin_yaw_rad = 0.0;
  bool have_resolution = false;
  bool have_origin = false;
  int line_number = 0;
  while (!text.empty()) {
    ++line_number;
    const std::size_t end = text.find('\n');
    const std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    const std::string_view view = Trim(line);
    if (view.empty() || view.front() == '#') continue;
    const std::size_t colon = view.find(':');
    if (colon == std::string_view::npos) {
      return Error{fmt::format("{}:{}: expected `key: value`", source, line_number)};
    }
    const std::string_view key = Trim(view.substr(0, colon));
    const std::string_view value = Trim(view.substr(colon + 1));
    if (key == "image") {
      fields.image = std::string(value);
    } else if (key == "resolution") {
      if (!ParseDouble(value, fields.resolution_m) || !(fields.resolution_m > 0) ||
          !std::isfinite(fields.resolution_m)) {
        return Error{fmt::format("{}:{}: bad resolution", source, line_number)};
      }
      have_resolution = true;
    } else if (key == "origin") {
      if (value.size() < 2 || value.front() != '[' || value.back() != ']') {
        return Error{fmt::format("{}:{}: origin must be [x, y, yaw]", source, line_number)};
      }
      std::string_view list = value.substr(1, value.size() - 2);
      double* targets[] = {&fields.origin_x_m, &fields.origin_y_m, &origin_yaw_rad};
      for (std::size_t i = 0; i < 3; ++i) {
        const std::size_t comma = list.find(',');
        if ((i < 2) == (comma == std::string_view::npos) ||
            !ParseDouble(list.substr(0, comma), *targets[i]) || !std::isfinite(*targets[i])) {
          return Error{fmt::format("{}:{}: origin must be [x, y, yaw]", source, line_number)};
        }
        list = comma == std::string_view::npos ? "" : list.substr(comma + 1);
      }
      have_origin = true;
    }
  }
  if (fields.image.empty() || !have_resolution || !have_origin) {
    return Error{source + ": needs image, resolution and origin"};
  }
  return fields;
}

Result<slam::MapImage> DecodePgm(std::string_view bytes, const std::string& where) {
  // Header: "P5" width height maxval, whitespace separated, '#' comments, one byte after maxval.
  std::size_t at = 0;
  const auto next_token = [&]() -> std::string_view {
    while (at < bytes.size()) {
      if (bytes[at] == '#') {
        while (at < bytes.size() && bytes[at] != '\n') ++at;
      } else if (std::isspace(static_cast<unsigned char>(bytes[at])) != 0) {
        ++at;
      } else {
        break;
      }
    }
    const std::size_t start = at;
    while (at < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[at])) == 0) ++at;
    return bytes.substr(start, at - start);
  };
  const std::string_view magic = next_token();
  const std::string_view width = next_token();
  const std::string_view height = next_token();
  const std::string_view maxval = next_token();
  if (magic != "P5") return Error{where + ": not a binary PGM (P5)"};
  std::size_t w = 0;
  std::size_t h = 0;
  const auto parse_size = [](std::string_view text, std::size_t& value) {
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    return error == std::errc() && end == text.data() + text.size() && !text.empty();
  };
  if (!parse_size(width, w) || !parse_size(height, h)) {
    return Error{where + ": bad width or height"};
  }
  if (maxval != "255") return Error{where + ": maxval must be 255"};
  if (w == 0 || h == 0 || w > 65536 || h > 65536) return Error{where + ": bad dimensions"};
  ++at;  // the single whitespace byte after maxval
  if (bytes.size() < at || bytes.size() - at != w * h) {
    return Error{fmt::format("{}: {} pixel bytes for {}x{} (truncated or torn)", where,
                             bytes.size() < at ? 0 : bytes.size() - at, w, h)};
  }
  slam::MapImage image;
  image.width = static_cast<int>(w);
  image.height = static_cast<int>(h);
  image.pixels.assign(bytes.begin() + static_cast<std::ptrdiff_t>(at), bytes.end());
  return image;
}

Result<slam::MapImage> LoadMap(const std::string& yaml_path) {
  std::ifstream yaml(yaml_path);
  if (!yaml) return Error{"cannot open map " + yaml_path};
  std::stringstream yaml_text;
  yaml_text << yaml.rdbuf();
  Result<MapYamlFields> fields = ParseMapYaml(yaml_text.str(), yaml_path);
  if (!fields.ok()) return fields.error();
  const fs::path pgm_path = fs::path(fields->image).is_absolute()
                                ? fs::path(fields->image)
                                : fs::path(yaml_path).parent_path() / fields->image;
  std::ifstream pgm(pgm_path, std::ios::binary);
  if (!pgm) return Error{fmt::format("{}: cannot open image {}", yaml_path, pgm_path.string())};
  std::stringstream buffer;
  buffer << pgm.rdbuf();
  Result<slam::MapImage> image = DecodePgm(buffer.str(), pgm_path.string());
  if (!image.ok()) return image.error();
  image->resolution_m = fields->resolution_m;
  image->origin_x_m = fields->origin_x_m;
  image->origin_y_m = fields->origin_y_m;
  return image;
}

}  // namespace doa::daemon
