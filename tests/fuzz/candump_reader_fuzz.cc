// libFuzzer target: arbitrary text through the candump log reader, strict and lenient. Every
// frame it accepts must format back to a line that parses to the same frame (µs stamps).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "drivers/can_odom/candump_log.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (bool skip : {false, true}) {
    const auto log = doa::can_odom::ParseCandumpLog(text, "fuzz", {.skip_bad_lines = skip});
    if (skip && !log.ok()) std::abort();  // lenient mode never fails
    if (!log.ok()) continue;
    for (doa::can_odom::CanFrame frame : log->frames) {
      if (frame.dlc > 8) std::abort();
      frame.stamp_ns -= frame.stamp_ns % 1000;  // the format keeps microseconds
      const std::string line = doa::can_odom::FormatCandumpLine(frame, "can0");
      if (line.empty()) std::abort();
      const auto parsed = doa::can_odom::ParseCandumpLine(line);
      if (!parsed.ok() || parsed->kind != doa::can_odom::LineKind::kFrame) std::abort();
      if (!(parsed->frame == frame)) std::abort();
    }
  }
  return 0;
}
