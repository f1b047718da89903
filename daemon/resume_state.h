// What a restarted doa-slamd resumes from: the best particle's occupancy grid cell for cell
// (hits, visits and mean hit point: the PGM keeps only a thresholded picture) and its pose and
// stamp at the moment the map was saved. `resume.state` beside the map, written atomically with
// every map save; little-endian, zlib-compressed tiles, CRC-32 of the payload. The reader checks
// every field against the file's size and caps what it allocates.
//
//   0  "DOARESUM"   8  u32 version (1)   12 u32 tile_count   16 f64 delta_m
//   24 f64 x_m  32 f64 y_m  40 f64 yaw_rad  48 i64 stamp_ns  56 u64 readings
//   64 u64 payload_bytes (compressed)   72 u32 payload_crc32   76 u32 reserved (0)
//   80 payload: zlib of tile_count × (i32 tx, i32 ty, 256 × (i16 mean_dx, i16 mean_dy,
//      u16 hits, u16 visits))
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/pose2d.h"
#include "common/result.h"
#include "slam/occupancy_grid.h"

namespace doa::daemon {

inline constexpr std::uint32_t kResumeStateVersion = 1;
// 65536 tiles = 16.8 M cells (a 200 m × 200 m building at 0.05 m): 134 MB uncompressed.
inline constexpr std::uint32_t kMaxResumeTiles = 65536;

// The grid's known tiles, raw (taken on the SLAM thread between two scans: a copy, no I/O).
struct GridTiles {
  double delta_m = 0.05;
  std::uint32_t tile_count = 0;
  std::vector<std::uint8_t> raw;  // tile_count × kResumeTileBytes
};
inline constexpr std::size_t kResumeTileBytes = 8 + 8 * slam::kTileSize * slam::kTileSize;

GridTiles CopyGridTiles(const slam::OccupancyGrid& grid);

struct ResumePoint {
  Pose2D map_pose;            // the best particle at the last reading before the save
  std::int64_t stamp_ns = 0;  // that reading's stamp
  std::uint64_t readings = 0;
};

// The file's bytes (compression happens here: call it off the real-time threads).
Result<std::string> EncodeResumeState(const GridTiles& tiles, const ResumePoint& point);

struct ResumeState {
  ResumePoint point;
  std::unique_ptr<slam::TilePool> pool;  // owns the grid's tiles
  std::unique_ptr<slam::OccupancyGrid> grid;
};
// Errors name the field ("resume.state: tile_count 70000 exceeds 65536").
Result<ResumeState> DecodeResumeState(std::string_view bytes, const std::string& source_name);
Result<ResumeState> ReadResumeState(const std::string& path);

}  // namespace doa::daemon
