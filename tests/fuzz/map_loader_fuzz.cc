// libFuzzer target: the daemon's map loader (ROS map_server YAML + binary PGM). The input is a
// YAML text, a NUL, then the PGM bytes. Errors are values; a decoded image has exactly
// width × height pixels within the loader's bounds.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "daemon/map_store.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::size_t split = bytes.find('\0');
  const std::string_view yaml = bytes.substr(0, split);
  const std::string_view pgm =
      split == std::string_view::npos ? std::string_view() : bytes.substr(split + 1);
  const auto fields = doa::daemon::ParseMapYaml(yaml, "map.yaml");
  if (fields.ok() && (fields->image.empty() || !(fields->resolution_m > 0))) std::abort();
  const auto image = doa::daemon::DecodePgm(pgm, "map.pgm");
  if (image.ok()) {
    if (image->width < 1 || image->height < 1 || image->width > 65536 || image->height > 65536) {
      std::abort();
    }
    if (image->pixels.size() !=
        static_cast<std::size_t>(image->width) * static_cast<std::size_t>(image->height)) {
      std::abort();
    }
  }
  return 0;
}
