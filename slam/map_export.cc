#include "slam/map_export.h"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>

#include "common/atomic_file.h"

namespace doa::slam {

MapImage RenderMap(const OccupancyGrid& map, double occupied_threshold) {
  MapImage image;
  image.resolution_m = map.delta_m();
  int min_ix = 0, min_iy = 0, max_ix = 0, max_iy = 0;
  if (!map.KnownBounds(min_ix, min_iy, max_ix, max_iy)) {
    image.width = image.height = 1;
    image.pixels.assign(1, kPixelUnknown);
    return image;
  }
  image.width = max_ix - min_ix + 1;
  image.height = max_iy - min_iy + 1;
  // Cell i is centred at i·delta, so its lower edge is at (i − 0.5)·delta.
  image.origin_x_m = (static_cast<double>(min_ix) - 0.5) * map.delta_m();
  image.origin_y_m = (static_cast<double>(min_iy) - 0.5) * map.delta_m();
  image.pixels.assign(
      static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height),
      kPixelUnknown);
  for (int iy = min_iy; iy <= max_iy; ++iy) {
    const auto row = static_cast<std::size_t>(max_iy - iy);
    for (int ix = min_ix; ix <= max_ix; ++ix) {
      const Cell& cell = map.At(ix, iy);
      if (cell.visits == 0) continue;
      const double occupancy = static_cast<double>(cell.hits) / static_cast<double>(cell.visits);
      image.pixels[row * static_cast<std::size_t>(image.width) +
                   static_cast<std::size_t>(ix - min_ix)] =
          occupancy > occupied_threshold ? kPixelOccupied : kPixelFree;
    }
  }
  return image;
}

std::string EncodePgm(const MapImage& image) {
  std::string out = fmt::format("P5\n# doa-slam map, {} m/cell\n{} {}\n255\n", image.resolution_m,
                                image.width, image.height);
  out.append(reinterpret_cast<const char*>(image.pixels.data()), image.pixels.size());
  return out;
}

std::string MapYaml(const MapImage& image, const std::string& image_file) {
  // map_server reads trinary PGMs with these thresholds: 0 → occupied, 254 → free, 205 → unknown.
  return fmt::format(
      "image: {}\nresolution: {}\norigin: [{:.6f}, {:.6f}, 0.0]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
      image_file, image.resolution_m, image.origin_x_m, image.origin_y_m);
}

namespace {

void AppendBigEndian32(std::string& out, std::uint32_t v) {
  out.push_back(static_cast<char>((v >> 24) & 0xFF));
  out.push_back(static_cast<char>((v >> 16) & 0xFF));
  out.push_back(static_cast<char>((v >> 8) & 0xFF));
  out.push_back(static_cast<char>(v & 0xFF));
}

// A PNG chunk: length, type, data, CRC-32 of type + data (PNG spec, section 5.3).
void AppendChunk(std::string& out, const char type[4], const std::string& data) {
  AppendBigEndian32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t type_at = out.size();
  out.append(type, 4);
  out.append(data);
  const auto* crc_start = reinterpret_cast<const Bytef*>(out.data() + type_at);
  const uLong crc = crc32(0L, crc_start, static_cast<uInt>(4 + data.size()));
  AppendBigEndian32(out, static_cast<std::uint32_t>(crc));
}

}  // namespace

Result<std::string> EncodePng(const MapImage& image) {
  // 8-bit greyscale, every scanline with filter type 0 (none), one zlib stream in one IDAT.
  std::string raw;
  raw.reserve(static_cast<std::size_t>(image.height) * (static_cast<std::size_t>(image.width) + 1));
  for (int y = 0; y < image.height; ++y) {
    raw.push_back('\0');
    raw.append(reinterpret_cast<const char*>(image.pixels.data()) +
                   static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width),
               static_cast<std::size_t>(image.width));
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::string packed(packed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size,
                reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()),
                Z_BEST_SPEED) != Z_OK) {
    return Error{"png: zlib compress failed"};
  }
  packed.resize(packed_size);

  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string header;
  AppendBigEndian32(header, static_cast<std::uint32_t>(image.width));
  AppendBigEndian32(header, static_cast<std::uint32_t>(image.height));
  header.push_back(8);  // bit depth
  header.push_back(0);  // colour type: greyscale
  header.push_back(0);  // compression: deflate
  header.push_back(0);  // filter method
  header.push_back(0);  // no interlace
  AppendChunk(png, "IHDR", header);
  AppendChunk(png, "IDAT", packed);
  AppendChunk(png, "IEND", std::string());
  return png;
}

Status WriteMapFiles(const OccupancyGrid& map, const std::string& base_path,
                     double occupied_threshold) {
  const MapImage image = RenderMap(map, occupied_threshold);
  const std::size_t slash = base_path.find_last_of('/');
  const std::string base_name =
      slash == std::string::npos ? base_path : base_path.substr(slash + 1);
  if (Status s = WriteFileAtomically(base_path + ".pgm", EncodePgm(image)); !s.ok()) return s;
  if (Status s = WriteFileAtomically(base_path + ".yaml", MapYaml(image, base_name + ".pgm"));
      !s.ok()) {
    return s;
  }
  auto png = EncodePng(image);
  if (!png.ok()) return png.error();
  return WriteFileAtomically(base_path + ".png", png.value());
}

}  // namespace doa::slam
