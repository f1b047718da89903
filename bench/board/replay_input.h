// The lidar half of a replay folder (docs/replay-format.md) as raw input for the parser budget:
// m10p.bin's bytes and m10p.index's packet records, loaded before anything is measured. (The
// filter budget reads scans + odometry through sim::ReplayFolderReader, as doa-offline does.)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/result.h"
#include "drivers/m10p/m10p_stream_writer.h"

namespace doa::board {

struct ReplayLidar {
  std::vector<std::uint8_t> bytes;          // m10p.bin
  std::vector<m10p::PacketRecord> packets;  // m10p.index
};

Result<ReplayLidar> LoadReplayLidar(const std::string& replay_dir);

}  // namespace doa::board
