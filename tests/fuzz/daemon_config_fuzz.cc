// libFuzzer target: arbitrary text as doa-slamd's TOML configuration. Parsing never crashes or
// throws; a text that parses gives a configuration that parses again from the shipped file's
// point of view (no key is accepted out of its range).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "daemon/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto config = doa::daemon::ParseConfig(text, "fuzz.toml");
  if (!config.ok()) {
    if (config.error().message.rfind("fuzz.toml", 0) != 0) std::abort();  // names the file
    return 0;
  }
  const doa::daemon::DaemonConfig& c = *config;
  if (c.lidar.baud < 1200 || c.lidar.baud > 4'000'000) std::abort();
  if (!(c.lidar.max_range_m > c.lidar.min_range_m)) std::abort();
  if (!std::isfinite(c.odometry.effective_track_width_m) ||
      c.odometry.effective_track_width_m < 0.05) {
    std::abort();
  }
  if (c.output.max_clients < 1 || c.control.max_output_bytes < 4096) std::abort();
  if (c.filter.particles < 1) std::abort();
  return 0;
}
