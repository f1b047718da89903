// doa-slam's outputs as JSON messages in Foxglove's schemas (@foxglove/schemas, copied under
// mcap/schemas/), for the recordings and the live view, so Foxglove Studio shows both as they
// are: the pose (foxglove.PoseInFrame), the map→base_link transform (foxglove.FrameTransform),
// the scan (foxglove.LaserScan), the particle cloud (foxglove.PosesInFrame), the health line
// (foxglove.Log), and the degeneracy factor in doa-slam's own doa.DegeneracyFactor.
// Stamps are nanoseconds on the daemon's clock (CLOCK_MONOTONIC, or a replay's own clock).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "common/embedded_file.h"
#include "common/laser_scan.h"
#include "common/pose2d.h"

namespace doa::mcap {

// Frame names.
inline constexpr std::string_view kMapFrame = "map";
inline constexpr std::string_view kBaseFrame = "base_link";
inline constexpr std::string_view kLaserFrame = "laser";

// The schema files: "foxglove.Grid.json", ..., "doa.DegeneracyFactor.json".
std::span<const EmbeddedFile> SchemaFiles();
// The JSON Schema text of `schema_name` ("foxglove.PoseInFrame"); empty when unknown.
std::string_view SchemaText(std::string_view schema_name);

std::string PoseInFrameJson(std::int64_t stamp_ns, std::string_view frame, const Pose2D& pose);
std::string FrameTransformJson(std::int64_t stamp_ns, std::string_view parent,
                               std::string_view child, const Pose2D& pose);
std::string PosesInFrameJson(std::int64_t stamp_ns, std::string_view frame,
                             std::span<const Pose2D> poses);

// foxglove.LaserScan wants equally spaced beams; the M10P's ~1667 are not quite. They are
// binned by bearing into `bins` over a full turn from −π (each bin keeps its nearest return;
// 0 = no return in the bin). The scan is placed in `frame` at `sensor_pose` (the laser's pose
// in that frame), so it needs no transform lookup.
inline constexpr int kLaserScanBins = 1440;  // 0.25°
std::string LaserScanJson(std::int64_t stamp_ns, std::string_view frame, const Pose2D& sensor_pose,
                          const LaserScan& scan, int bins = kLaserScanBins);

// foxglove.Log levels.
enum class LogLevel : int { kInfo = 2, kWarning = 3, kError = 4 };
std::string LogJson(std::int64_t stamp_ns, LogLevel level, std::string_view message,
                    std::string_view name);

std::string DegeneracyFactorJson(std::int64_t stamp_ns, double factor, double neff, bool updated,
                                 std::uint64_t updates);

// RFC 4648 base64 (foxglove.Grid's data in JSON).
std::string Base64(std::span<const std::uint8_t> bytes);

}  // namespace doa::mcap
