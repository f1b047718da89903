// Reads a replay folder (docs/replay-format.md) through the real drivers: m10p.bin is fed packet
// by packet at its m10p.index stamps into the M10P decoder (parser + scan assembler), and
// odom.candump's frames into the AgileX protocol and the wheel-odometry integrator, merged in
// stamp order exactly as the simulator fed them; each decoded revolution comes out with the
// odometry pose at its stamp (sim/scan_odometry_join.h). The decoder geometry and the track
// width come from meta.txt. This is what doa-offline reads for a replay folder.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "common/laser_scan.h"
#include "common/pose2d.h"
#include "common/result.h"
#include "drivers/can_odom/wheel_odometry.h"
#include "drivers/m10p/scan_assembler.h"
#include "sim/scan_odometry_join.h"

namespace doa::sim {

// meta.txt: `key=value` lines.
class ReplayMeta {
 public:
  static Result<ReplayMeta> Read(const std::string& path);
  bool Has(const std::string& key) const { return values_.count(key) > 0; }
  std::string Get(const std::string& key, const std::string& fallback = "") const;
  // A number; an absent key gives `fallback`, a malformed one an error naming key and file.
  Result<double> Number(const std::string& key, double fallback) const;
  Result<bool> Flag(const std::string& key, bool fallback) const;

 private:
  std::string path_;
  std::map<std::string, std::string> values_;
};

struct ReplayReaderStats {
  std::uint64_t packets_fed = 0;
  std::uint64_t can_frames_fed = 0;
  JoinStats join;
  m10p::ScanAssemblerStats assembler;
  can_odom::WheelOdometryStats odometry;
};

class ReplayFolderReader {
 public:
  static Result<std::unique_ptr<ReplayFolderReader>> Open(const std::string& dir);
  ~ReplayFolderReader();

  // The next revolution with its odometry pose; false at the end of the folder.
  Result<bool> Next(JoinedScan& out);
  const ReplayMeta& meta() const;
  ReplayReaderStats stats() const;
  // The laser pose in the robot frame recorded in meta.txt.
  Pose2D laser_mount() const;

 private:
  struct Impl;
  explicit ReplayFolderReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace doa::sim
