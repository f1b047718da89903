// doa-offline's input: a CARMEN log, or a replay folder (docs/replay-format.md) read through the
// real drivers — m10p.bin through the M10P decoder, odom.candump through the AgileX integrator
// (sim/replay_reader.h) — so an offline run sees exactly the scans and odometry the daemon
// would. Written by the simulator engineer for the filter's tool.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "common/result.h"
#include "mcap/mcap_log_reader.h"
#include "sim/replay_reader.h"
#include "tools/carmen/carmen_reader.h"

namespace doa::offline {

// A folder with meta.txt, m10p.bin, m10p.index and odom.candump.
bool IsReplayFolder(const std::string& path);

class LogReader {
 public:
  // A replay folder (IsReplayFolder), a recording (FILE.mcap) or a CARMEN .clf / .clf.gz file.
  static Result<LogReader> Open(const std::string& path);

  // Next reading: scan, odometry at scan.first_stamp_ns, laser pose; false at the end.
  Result<bool> Next(carmen::LaserReading& out);
  std::size_t stamps_backwards() const;

 private:
  std::optional<carmen::CarmenReader> carmen_;
  std::unique_ptr<sim::ReplayFolderReader> replay_;
  std::unique_ptr<mcap::McapLogReader> mcap_;
  std::unique_ptr<sim::JoinedScan> joined_;
  std::size_t readings_ = 0;
};

}  // namespace doa::offline
