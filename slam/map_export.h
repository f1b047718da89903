// Map export for people and for ROS tools: an occupancy image (ROS map_server convention:
// occupied 0, free 254, unknown 205, row 0 at the top = largest y), written as PGM + YAML and as
// PNG (our own small encoder on zlib's compress()).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/result.h"
#include "slam/occupancy_grid.h"

namespace doa::slam {

struct MapImage {
  int width = 0;
  int height = 0;
  double resolution_m = 0.05;
  double origin_x_m = 0.0;  // world position of the lower-left corner of the lower-left pixel
  double origin_y_m = 0.0;
  std::vector<std::uint8_t> pixels;  // row-major, row 0 = top
};

inline constexpr std::uint8_t kPixelOccupied = 0;
inline constexpr std::uint8_t kPixelFree = 254;
inline constexpr std::uint8_t kPixelUnknown = 205;

// Occupied when hits / visits > occupied_threshold (slam_gmapping's occ_thresh 0.25); free when
// visited and not occupied; unknown when never visited. An empty map gives a 1×1 unknown image.
MapImage RenderMap(const OccupancyGrid& map, double occupied_threshold = 0.25);

std::string EncodePgm(const MapImage& image);
// `image_file` is the PGM's name as the YAML refers to it (relative to the YAML's folder).
std::string MapYaml(const MapImage& image, const std::string& image_file);
Result<std::string> EncodePng(const MapImage& image);

// Writes <base>.pgm, <base>.yaml and <base>.png (atomically, each).
Status WriteMapFiles(const OccupancyGrid& map, const std::string& base_path,
                     double occupied_threshold = 0.25);

}  // namespace doa::slam
