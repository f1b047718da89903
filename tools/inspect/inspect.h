// doa-inspect: decode a raw M10P byte capture or a candump log through the real drivers and
// print a per-scan / per-frame summary whose last line is machine readable:
//   scans=N points=N valid_points=N resyncs=N bad_length=N bad_tail=N
//   frames=N odom_frames=N unknown=N final_x_m=X final_y_m=Y final_yaw_rad=Z
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

#include "common/result.h"
#include "drivers/can_odom/wheel_odometry.h"
#include "drivers/m10p/m10p_geometry.h"

namespace doa::inspect {

struct M10pInspectOptions {
  m10p::M10pGeometry geometry;
  // Timing index (m10p.index); empty: FILE's sibling m10p.index if FILE is named m10p.bin,
  // else the stream is timed at the link rate (20 µs per byte from the start of the file).
  std::string index_path;
  bool per_scan_lines = true;
};

struct M10pSummary {
  std::uint64_t scans = 0;
  std::uint64_t points = 0;
  std::uint64_t valid_points = 0;
  std::uint64_t resyncs = 0;
  std::uint64_t bad_length = 0;
  std::uint64_t bad_tail = 0;
};

Result<M10pSummary> InspectM10p(const std::string& path, const M10pInspectOptions& options,
                                std::ostream& out);
std::string FormatM10pSummary(const M10pSummary& summary);

struct CandumpInspectOptions {
  can_odom::WheelOdometryOptions odometry;
  bool skip_bad_lines = false;
  bool per_frame_lines = true;
};

struct CandumpSummary {
  std::uint64_t frames = 0;
  std::uint64_t odom_frames = 0;  // 0x311 wheel odometer frames
  std::uint64_t unknown = 0;      // ids the AgileX protocol does not know
  double final_x_m = 0.0;
  double final_y_m = 0.0;
  double final_yaw_rad = 0.0;
};

Result<CandumpSummary> InspectCandump(const std::string& path, const CandumpInspectOptions& options,
                                      std::ostream& out);
std::string FormatCandumpSummary(const CandumpSummary& summary);

// Writes a tiny replay-style sample with the drivers' encoders: DIR/m10p.bin + DIR/m10p.index
// (2 revolutions of a 4 m × 3 m room seen from its centre) and DIR/odom.candump (1 s straight
// at 0.3 m/s, then a quarter turn in place, with 0x311, 0x221 and 0x211 frames).
Status WriteSample(const std::string& folder);

}  // namespace doa::inspect
