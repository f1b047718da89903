#include "daemon/resume_state.h"

#include <fmt/format.h>
#include <zlib.h>

#include <cstring>
#include <fstream>
#include <sstream>

namespace doa::daemon {
namespace {

constexpr char kMagic[8] = {'D', 'O', 'A', 'R', 'E', 'S', 'U', 'M'};
constexpr std::size_t kHeaderBytes = 80;

template <class T>
void Put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // little-endian hosts only (x86-64, aarch64)
  out.append(bytes, sizeof(T));
}

template <class T>
T Get(std::string_view bytes, std::size_t at) {
  T value;
  std::memcpy(&value, bytes.data() + at, sizeof(T));
  return value;
}

}  // namespace

GridTiles CopyGridTiles(const slam::OccupancyGrid& grid) {
  GridTiles out;
  out.delta_m = grid.delta_m();
  const slam::TileWindow& window = grid.window();
  for (int ty = window.min_ty; ty < window.min_ty + window.tiles_y; ++ty) {
    for (int tx = window.min_tx; tx < window.min_tx + window.tiles_x; ++tx) {
      const slam::Tile* tile = grid.TileAt(tx, ty);
      if (tile == nullptr) continue;
      const std::size_t at = out.raw.size();
      out.raw.resize(at + kResumeTileBytes);
      std::uint8_t* p = out.raw.data() + at;
      const std::int32_t coords[2] = {tx, ty};
      std::memcpy(p, coords, 8);
      p += 8;
      for (std::size_t c = 0; c < static_cast<std::size_t>(slam::kTileSize * slam::kTileSize);
           ++c) {
        const slam::Cell& cell = tile->cells[c];
        const std::uint16_t fields[4] = {static_cast<std::uint16_t>(cell.mean_dx),
                                         static_cast<std::uint16_t>(cell.mean_dy), cell.hits,
                                         cell.visits};
        std::memcpy(p, fields, 8);
        p += 8;
      }
      ++out.tile_count;
    }
  }
  return out;
}

Result<std::string> EncodeResumeState(const GridTiles& tiles, const ResumePoint& point) {
  if (tiles.tile_count > kMaxResumeTiles) {
    return Error{
        fmt::format("resume state: {} tiles exceed {}", tiles.tile_count, kMaxResumeTiles)};
  }
  uLongf compressed_size = compressBound(static_cast<uLong>(tiles.raw.size()));
  std::string payload(compressed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(payload.data()), &compressed_size, tiles.raw.data(),
                static_cast<uLong>(tiles.raw.size()), 1) != Z_OK) {
    return Error{"resume state: zlib compress failed"};
  }
  payload.resize(compressed_size);
  std::string out;
  out.reserve(kHeaderBytes + payload.size());
  out.append(kMagic, sizeof kMagic);
  Put<std::uint32_t>(out, kResumeStateVersion);
  Put<std::uint32_t>(out, tiles.tile_count);
  Put<double>(out, tiles.delta_m);
  Put<double>(out, point.map_pose.x_m);
  Put<double>(out, point.map_pose.y_m);
  Put<double>(out, point.map_pose.yaw_rad);
  Put<std::int64_t>(out, point.stamp_ns);
  Put<std::uint64_t>(out, point.readings);
  Put<std::uint64_t>(out, payload.size());
  Put<std::uint32_t>(
      out, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(payload.data()),
                                            static_cast<uInt>(payload.size()))));
  Put<std::uint32_t>(out, 0);
  out += payload;
  return out;
}

Result<ResumeState> DecodeResumeState(std::string_view bytes, const std::string& source) {
  const auto fail = [&](const std::string& what) { return Error{source + ": " + what}; };
  if (bytes.size() < kHeaderBytes) {
    return fail(
        fmt::format("{} bytes, shorter than the {}-byte header", bytes.size(), kHeaderBytes));
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) return fail("not a resume state");
  const auto version = Get<std::uint32_t>(bytes, 8);
  if (version != kResumeStateVersion) {
    return fail(fmt::format("version {} (this daemon reads {})", version, kResumeStateVersion));
  }
  const auto tile_count = Get<std::uint32_t>(bytes, 12);
  if (tile_count == 0 || tile_count > kMaxResumeTiles) {
    return fail(fmt::format("tile_count {} is not in [1, {}]", tile_count, kMaxResumeTiles));
  }
  const auto delta_m = Get<double>(bytes, 16);
  if (!(delta_m >= 0.001 && delta_m <= 10.0)) return fail(fmt::format("delta_m {}", delta_m));
  ResumeState state;
  state.point.map_pose = {Get<double>(bytes, 24), Get<double>(bytes, 32), Get<double>(bytes, 40)};
  const Pose2D& pose = state.point.map_pose;
  // Within the grid's ±50 km index range and a real angle.
  for (double v : {pose.x_m, pose.y_m}) {
    if (!(std::abs(v) < 50'000.0)) return fail(fmt::format("pose coordinate {}", v));
  }
  if (!(std::abs(pose.yaw_rad) <= 7.0)) return fail(fmt::format("yaw_rad {}", pose.yaw_rad));
  state.point.map_pose.yaw_rad = NormalizeAngleRad(pose.yaw_rad);
  state.point.stamp_ns = Get<std::int64_t>(bytes, 48);
  state.point.readings = Get<std::uint64_t>(bytes, 56);
  const auto payload_bytes = Get<std::uint64_t>(bytes, 64);
  if (payload_bytes != bytes.size() - kHeaderBytes) {
    return fail(fmt::format("payload_bytes {} but {} bytes follow the header (truncated?)",
                            payload_bytes, bytes.size() - kHeaderBytes));
  }
  const std::string_view payload = bytes.substr(kHeaderBytes);
  const auto stored_crc = Get<std::uint32_t>(bytes, 72);
  const auto crc = static_cast<std::uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(payload.data()), static_cast<uInt>(payload.size())));
  if (crc != stored_crc) {
    return fail(
        fmt::format("payload_crc32 {:08x} does not match the payload ({:08x})", stored_crc, crc));
  }
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(tile_count) * kResumeTileBytes);
  uLongf raw_size = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &raw_size, reinterpret_cast<const Bytef*>(payload.data()),
                 static_cast<uLong>(payload.size())) != Z_OK ||
      raw_size != raw.size()) {
    return fail(fmt::format("the payload does not inflate to {} tiles", tile_count));
  }
  state.pool = std::make_unique<slam::TilePool>();
  state.grid = std::make_unique<slam::OccupancyGrid>(*state.pool, delta_m);
  // Bounds first (one window for every tile), then the cells.
  constexpr int kMaxTileIndex = (50'000 * 100) >> slam::kTileShift;  // ±50 km at 1 cm cells
  int min_tx = 0, min_ty = 0, max_tx = 0, max_ty = 0;
  for (std::uint32_t t = 0; t < tile_count; ++t) {
    std::int32_t coords[2];
    std::memcpy(coords, raw.data() + t * kResumeTileBytes, 8);
    if (std::abs(coords[0]) > kMaxTileIndex || std::abs(coords[1]) > kMaxTileIndex) {
      return fail(
          fmt::format("tile {} at ({}, {}) is outside the map's range", t, coords[0], coords[1]));
    }
    if (t == 0 || coords[0] < min_tx) min_tx = coords[0];
    if (t == 0 || coords[1] < min_ty) min_ty = coords[1];
    if (t == 0 || coords[0] > max_tx) max_tx = coords[0];
    if (t == 0 || coords[1] > max_ty) max_ty = coords[1];
  }
  // The window holds pointers for every tile in the bounding box: cap it like the tiles.
  const std::int64_t box = std::int64_t{max_tx - min_tx + 1} * std::int64_t{max_ty - min_ty + 1};
  if (box > std::int64_t{16} * kMaxResumeTiles) {
    return fail(fmt::format("tiles span a {}-tile bounding box", box));
  }
  state.grid->EnsureWindow(slam::OccupancyGrid::WindowCovering(
      state.grid->window(), min_tx << slam::kTileShift, min_ty << slam::kTileShift,
      (max_tx << slam::kTileShift) + slam::kTileMask,
      (max_ty << slam::kTileShift) + slam::kTileMask));
  for (std::uint32_t t = 0; t < tile_count; ++t) {
    const std::uint8_t* p = raw.data() + t * kResumeTileBytes;
    std::int32_t coords[2];
    std::memcpy(coords, p, 8);
    p += 8;
    for (int c = 0; c < slam::kTileSize * slam::kTileSize; ++c, p += 8) {
      std::uint16_t f[4];
      std::memcpy(f, p, 8);
      if (f[3] == 0) continue;  // never visited: unknown
      if (f[2] > f[3])
        return fail(fmt::format("tile {} cell {}: hits {} > visits {}", t, c, f[2], f[3]));
      slam::Cell cell;
      cell.mean_dx = static_cast<std::int16_t>(f[0]);
      cell.mean_dy = static_cast<std::int16_t>(f[1]);
      cell.hits = f[2];
      cell.visits = f[3];
      state.grid->SetCell((coords[0] << slam::kTileShift) | (c & slam::kTileMask),
                          (coords[1] << slam::kTileShift) | (c >> slam::kTileShift), cell);
    }
  }
  return state;
}

Result<ResumeState> ReadResumeState(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return Error{"cannot open " + path};
  std::stringstream buffer;
  buffer << file.rdbuf();
  return DecodeResumeState(buffer.str(), path);
}

}  // namespace doa::daemon
