// libFuzzer target: arbitrary text as CARMEN log lines (FLASER / ROBOTLASER1) and ipc stamps,
// line by line as the reader parses them. Errors are values; a parsed reading has at most
// LaserScan::kMaxBeams beams.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tools/carmen/carmen_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  doa::carmen::LaserReading reading;
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    const std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    if (doa::carmen::ParseLaserLine(line, {}, reading).ok()) {
      if (reading.scan.beam_count > doa::LaserScan::kMaxBeams) std::abort();
    }
    static_cast<void>(doa::carmen::ParseStampNs(line.substr(0, line.find(' '))));
  }
  return 0;
}
