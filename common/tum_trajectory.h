// Trajectories in the TUM format (as evo reads it): one pose a line, `t x y z qx qy qz qw`,
// t in seconds. Planar poses: z = 0 and the quaternion is a rotation about z.
#pragma once

#include <string>
#include <vector>

#include "common/pose2d.h"
#include "common/result.h"

namespace doa {

struct StampedPose {
  double stamp_s = 0.0;
  Pose2D pose;
};

using Trajectory = std::vector<StampedPose>;

// One TUM line without the newline, 9 significant digits for poses and µs for stamps.
std::string FormatTumLine(const StampedPose& stamped);
std::string FormatTum(const Trajectory& trajectory);
Status WriteTumFile(const std::string& path, const Trajectory& trajectory);
// Reads a TUM file; '#' comments and blank lines are skipped. A malformed line is an error
// naming the file and line; a quaternion that is not a pure yaw rotation is projected to yaw.
Result<Trajectory> ReadTumFile(const std::string& path);
Result<Trajectory> ParseTum(const std::string& text, const std::string& source_name);

}  // namespace doa
