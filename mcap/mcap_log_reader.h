// doa-offline's reader for a recording (`doa-offline --log FILE.mcap`): the same merge as
// sim::ReplayFolderReader does for a replay folder — /m10p/raw messages into the M10P decoder at
// their stamps, /can/frames into the AgileX protocol and the wheel-odometry integrator, in stamp
// order (CAN first on equal stamps) — and each revolution out with the odometry at its stamp.
// Geometry, mounting and track width come from the "doa.replay_meta" record. A recording of a
// replay folder therefore gives the folder's scans, bit for bit.
#pragma once

#include <memory>
#include <string>

#include "common/pose2d.h"
#include "common/result.h"
#include "mcap/mcap_format.h"
#include "sim/scan_odometry_join.h"

namespace doa::mcap {

class McapLogReader {
 public:
  static Result<std::unique_ptr<McapLogReader>> Open(const std::string& path);
  ~McapLogReader();

  // The next revolution with its odometry pose; false at the end (a truncated recording ends
  // at its last whole chunk).
  Result<bool> Next(sim::JoinedScan& out);
  Pose2D laser_mount() const;
  const StringMap& meta() const;
  // Why the recording ended early ("" when it was closed properly).
  std::string end_note() const;

 private:
  struct Impl;
  explicit McapLogReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace doa::mcap
