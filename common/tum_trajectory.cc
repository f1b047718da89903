#include "common/tum_trajectory.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/atomic_file.h"

namespace doa {

std::string FormatTumLine(const StampedPose& stamped) {
  const double half_yaw = 0.5 * stamped.pose.yaw_rad;
  char line[160];
  std::snprintf(line, sizeof line, "%.6f %.9g %.9g 0 0 0 %.9g %.9g", stamped.stamp_s,
                stamped.pose.x_m, stamped.pose.y_m, std::sin(half_yaw), std::cos(half_yaw));
  return line;
}

std::string FormatTum(const Trajectory& trajectory) {
  std::string text = "# timestamp tx ty tz qx qy qz qw\n";
  for (const StampedPose& stamped : trajectory) {
    text += FormatTumLine(stamped);
    text += '\n';
  }
  return text;
}

Status WriteTumFile(const std::string& path, const Trajectory& trajectory) {
  return WriteFileAtomically(path, FormatTum(trajectory));
}

Result<Trajectory> ParseTum(const std::string& text, const std::string& source_name) {
  Trajectory trajectory;
  std::istringstream stream(text);
  std::string line;
  int line_number = 0;
  while (std::getline(stream, line)) {
    ++line_number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    double v[8];
    for (double& value : v) {
      if (!(fields >> value)) {
        return Error{source_name + ":" + std::to_string(line_number) +
                     ": expected 8 numbers `t x y z qx qy qz qw`"};
      }
    }
    for (double value : v) {
      if (!std::isfinite(value)) {
        return Error{source_name + ":" + std::to_string(line_number) + ": non-finite value"};
      }
    }
    // A stamp or coordinate no trajectory has (found by tests/fuzz/tum_reader_fuzz: 4e124 s read
    // back as a line FormatTumLine cannot hold).
    if (std::abs(v[0]) > 1e12 || std::abs(v[1]) > 1e9 || std::abs(v[2]) > 1e9 ||
        std::abs(v[3]) > 1e9) {
      return Error{source_name + ":" + std::to_string(line_number) +
                   ": stamp or position out of range (|t| <= 1e12 s, |x|, |y|, |z| <= 1e9 m)"};
    }
    const double qx = v[4], qy = v[5], qz = v[6], qw = v[7];
    if (std::abs(qx * qx + qy * qy + qz * qz + qw * qw - 1.0) > 1e-3) {
      return Error{source_name + ":" + std::to_string(line_number) +
                   ": quaternion is not of unit length"};
    }
    // Yaw of the rotation, valid also when a small roll/pitch is present.
    const double yaw = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
    trajectory.push_back({v[0], {v[1], v[2], yaw}});
  }
  return trajectory;
}

Result<Trajectory> ReadTumFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) return Error{"cannot open trajectory " + path};
  std::stringstream buffer;
  buffer << file.rdbuf();
  return ParseTum(buffer.str(), path);
}

}  // namespace doa
