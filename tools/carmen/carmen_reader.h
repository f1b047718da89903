// Reader for CARMEN text logs (plain or gzip, e.g. the Kümmerle et al. 2009 benchmark logs):
// FLASER and ROBOTLASER1 laser readings with their odometry pose, ODOM lines checked and
// counted. A malformed line is an error naming the file, the line number and the problem.
//
// Beam angles (not in FLASER lines): the CARMEN convention, first beam at −90°, resolution
// 180° / n (180 beams: 1°, 360 beams: 0.5°), counter-clockwise. Ranges ≥ no_return_range_m
// (81.91 m in these logs) become kNoReturnRange. Stamps are the ipc_timestamp, parsed exactly to
// the nanosecond. Stamps that go backwards (631 times in the Intel log) are counted, not fatal:
// readings come out in file order, which is the order the odometry on the lines follows.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "common/laser_scan.h"
#include "common/pose2d.h"
#include "common/result.h"

namespace doa::carmen {

struct ReaderOptions {
  double no_return_range_m = 80.0;
  float max_range_m = 81.9F;  // written to LaserScan::max_range_m
};

struct LaserReading {
  LaserScan scan;     // stamps = ipc_timestamp
  Pose2D odometry;    // FLASER odom_x odom_y odom_theta / ROBOTLASER1 robot pose
  Pose2D laser_pose;  // FLASER x y theta / ROBOTLASER1 laser pose (as logged)
  std::size_t line = 0;
};

struct ReaderStats {
  std::size_t lines = 0;
  std::size_t laser_readings = 0;
  std::size_t odometry_lines = 0;
  std::size_t other_lines = 0;  // comments, blank lines and message types we do not use
  std::size_t stamps_backwards = 0;
};

// Parses an ipc_timestamp such as "976052857.337530" into nanoseconds, exactly.
Result<std::int64_t> ParseStampNs(std::string_view text);

// Parses one FLASER or ROBOTLASER1 line (without the newline).
Status ParseLaserLine(std::string_view line, const ReaderOptions& options, LaserReading& out);

class CarmenReader {
 public:
  ~CarmenReader();
  CarmenReader(CarmenReader&&) noexcept;
  CarmenReader& operator=(CarmenReader&&) noexcept;

  static Result<CarmenReader> Open(const std::string& path, const ReaderOptions& options = {});

  // Next laser reading in file order: true when `out` was filled, false at the end of the log.
  Result<bool> Next(LaserReading& out);
  const ReaderStats& stats() const;

 private:
  struct State;
  explicit CarmenReader(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace doa::carmen
