#include "daemon/liveview/grid_message.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "mcap/foxglove_json.h"

namespace doa::liveview {
namespace {

constexpr std::int8_t kFree = 0;
constexpr std::int8_t kOccupied = 100;
constexpr std::int8_t kUnknown = -1;

}  // namespace

GridMessage GridJson(std::int64_t stamp_ns, const slam::MapImage& image, std::int64_t max_cells) {
  GridMessage out;
  const std::int64_t cells = static_cast<std::int64_t>(image.width) * image.height;
  int k = 1;
  while (cells > 0 &&
         (cells + static_cast<std::int64_t>(k) * k - 1) / (static_cast<std::int64_t>(k) * k) >
             std::max<std::int64_t>(max_cells, 1)) {
    ++k;
  }
  out.downsample = k;
  out.width = (image.width + k - 1) / k;
  out.height = (image.height + k - 1) / k;
  std::vector<std::uint8_t> data(
      static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height),
      static_cast<std::uint8_t>(kUnknown));
  for (int gy = 0; gy < out.height; ++gy) {
    for (int gx = 0; gx < out.width; ++gx) {
      bool occupied = false;
      bool free = false;
      for (int dy = 0; dy < k; ++dy) {
        const int y = gy * k + dy;  // from the lower edge
        if (y >= image.height) break;
        const int row = image.height - 1 - y;  // the image's row 0 is the top
        for (int dx = 0; dx < k; ++dx) {
          const int x = gx * k + dx;
          if (x >= image.width) break;
          const std::uint8_t pixel =
              image.pixels[static_cast<std::size_t>(row) * static_cast<std::size_t>(image.width) +
                           static_cast<std::size_t>(x)];
          occupied = occupied || pixel == slam::kPixelOccupied;
          free = free || pixel == slam::kPixelFree;
        }
      }
      const std::int8_t value = occupied ? kOccupied : free ? kFree : kUnknown;
      if (value != kUnknown) ++out.known_cells;
      data[static_cast<std::size_t>(gy) * static_cast<std::size_t>(out.width) +
           static_cast<std::size_t>(gx)] = static_cast<std::uint8_t>(value);
    }
  }
  const std::int64_t clamped = std::max<std::int64_t>(stamp_ns, 0);
  const double cell_m = image.resolution_m * k;
  const nlohmann::json grid = {
      {"timestamp", {{"sec", clamped / 1'000'000'000}, {"nsec", clamped % 1'000'000'000}}},
      {"frame_id", mcap::kMapFrame},
      {"pose",
       {{"position", {{"x", image.origin_x_m}, {"y", image.origin_y_m}, {"z", 0.0}}},
        {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}}}},
      {"column_count", out.width},
      {"cell_size", {{"x", cell_m}, {"y", cell_m}}},
      {"row_stride", out.width},
      {"cell_stride", 1},
      {"fields", nlohmann::json::array({{{"name", "occupancy"}, {"offset", 0}, {"type", 2}}})},
      {"data", mcap::Base64(data)}};
  out.json = grid.dump();
  return out;
}

}  // namespace doa::liveview
