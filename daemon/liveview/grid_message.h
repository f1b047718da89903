// The map as a foxglove.Grid (JSON): one INT8 field "occupancy" in the ROS OccupancyGrid
// convention (0 free, 100 occupied, -1 unknown), rows from the map's lower edge up, the
// grid's corner at the map origin. A map of more than max_cells cells is max-pooled by the
// smallest integer factor that fits (a coarse cell is occupied if any of its cells is, else
// free if any is free), so walls survive the downsampling.
#pragma once

#include <cstdint>
#include <string>

#include "slam/map_export.h"

namespace doa::liveview {

struct GridMessage {
  std::string json;
  int downsample = 1;  // cells per grid cell along each axis
  int width = 0;       // of the grid sent
  int height = 0;
  std::int64_t known_cells = 0;
};

GridMessage GridJson(std::int64_t stamp_ns, const slam::MapImage& image, std::int64_t max_cells);

}  // namespace doa::liveview
