// doa-inspect: decode sensor captures through the real drivers (see tools/inspect/inspect.h).
#include <cstdlib>
#include <iostream>
#include <string>
#include <string_view>

#include "tools/inspect/inspect.h"

namespace {

constexpr char kUsage[] =
    "usage:\n"
    "  doa-inspect m10p FILE [--index FILE] [--counter-clockwise] [--angle-offset-deg D]\n"
    "                        [--high-reflection] [--quiet]\n"
    "  doa-inspect candump FILE [--track-width-m B] [--skip-bad-lines] [--quiet]\n"
    "  doa-inspect make-sample DIR   (writes m10p.bin, m10p.index, odom.candump)\n"
    "The last line of m10p/candump output is machine readable.\n";

int Fail(const std::string& message) {
  std::cerr << "doa-inspect: " << message << "\n";
  return 1;
}

// Parses a number argument, naming the flag on failure.
bool ParseDouble(std::string_view flag, const char* text, double* value) {
  char* end = nullptr;
  *value = std::strtod(text, &end);
  if (end == text || *end != '\0') {
    std::cerr << "doa-inspect: " << flag << " needs a number, got `" << text << "`\n";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string_view command = argv[1];
  const std::string path = argv[2];
  if (command == "make-sample") {
    const doa::Status status = doa::inspect::WriteSample(path);
    if (!status.ok()) return Fail(status.error().message);
    std::cout << "wrote " << path << "/m10p.bin, m10p.index, odom.candump\n";
    return 0;
  }
  if (command == "m10p") {
    doa::inspect::M10pInspectOptions options;
    for (int i = 3; i < argc; ++i) {
      const std::string_view arg = argv[i];
      if (arg == "--counter-clockwise") {
        options.geometry.clockwise = false;
      } else if (arg == "--high-reflection") {
        options.geometry.high_reflection_mode = true;
      } else if (arg == "--quiet") {
        options.per_scan_lines = false;
      } else if (arg == "--index" && i + 1 < argc) {
        options.index_path = argv[++i];
      } else if (arg == "--angle-offset-deg" && i + 1 < argc) {
        if (!ParseDouble(arg, argv[++i], &options.geometry.angle_offset_deg)) return 2;
      } else {
        return Fail("unknown or incomplete option `" + std::string(arg) + "`\n" + kUsage);
      }
    }
    const auto summary = doa::inspect::InspectM10p(path, options, std::cout);
    if (!summary.ok()) return Fail(summary.error().message);
    std::cout << doa::inspect::FormatM10pSummary(*summary) << "\n";
    return 0;
  }
  if (command == "candump") {
    doa::inspect::CandumpInspectOptions options;
    for (int i = 3; i < argc; ++i) {
      const std::string_view arg = argv[i];
      if (arg == "--skip-bad-lines") {
        options.skip_bad_lines = true;
      } else if (arg == "--quiet") {
        options.per_frame_lines = false;
      } else if (arg == "--track-width-m" && i + 1 < argc) {
        if (!ParseDouble(arg, argv[++i], &options.odometry.effective_track_width_m)) return 2;
        if (!(options.odometry.effective_track_width_m > 0.0)) {
          return Fail("--track-width-m must be > 0");
        }
      } else {
        return Fail("unknown or incomplete option `" + std::string(arg) + "`\n" + kUsage);
      }
    }
    const auto summary = doa::inspect::InspectCandump(path, options, std::cout);
    if (!summary.ok()) return Fail(summary.error().message);
    std::cout << doa::inspect::FormatCandumpSummary(*summary) << "\n";
    return 0;
  }
  std::cerr << kUsage;
  return 2;
}
