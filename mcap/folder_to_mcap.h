// A replay folder (docs/replay-format.md) as a recording: m10p.bin cut at m10p.index's packet
// offsets into /m10p/raw messages stamped like the index (the bytes before the first offset
// go with the first packet, as m10p::ReplayByteSource delivers them), odom.candump's frames as
// /can/frames, gt.tum as /ground_truth, meta.txt as the "doa.replay_meta" metadata, all in
// stamp order. `doa-sim run --mcap` and `doa-mcap convert` write it.
#pragma once

#include <cstdint>
#include <string>

#include "common/result.h"
#include "mcap/mcap_writer.h"

namespace doa::mcap {

struct ConvertSummary {
  std::uint64_t lidar_messages = 0;
  std::uint64_t can_messages = 0;
  std::uint64_t ground_truth_messages = 0;
  std::uint64_t file_bytes = 0;
};

Result<ConvertSummary> ConvertReplayFolder(const std::string& folder, const std::string& out_path,
                                           const WriterOptions& options = {});

// meta.txt's key=value lines ('#' comments and blank lines skipped).
Result<StringMap> ReadMetaFile(const std::string& path);

}  // namespace doa::mcap
