// [record]: what the daemon writes to MCAP recordings (docs/daemon/recording.md).
// Off by default. The reader is in record_config.cc, beside the other tables' readers.
#pragma once

#include <cstdint>
#include <string>

namespace doa::daemon {

class ConfigTable;

struct RecordConfig {
  bool enabled = false;
  std::string directory;  // "" : <[output] state_dir>/recordings
  std::string file_prefix = "doa";
  std::string compression = "zstd";  // "zstd" or "none"
  // A chunk is written at least this often and when it holds chunk_kb: a killed daemon's
  // recording loses at most the last chunk_period_s.
  double chunk_period_s = 1.0;
  std::int64_t chunk_kb = 1024;
  // Rotation: a new file after max_file_mb or max_file_s, whichever comes first.
  std::int64_t max_file_mb = 256;
  double max_file_s = 3600.0;
  // Disk bound: the oldest recordings of this prefix are deleted while the folder holds more
  // than max_total_mb; recording pauses (counted) while the filesystem has less than
  // min_free_mb free.
  std::int64_t max_total_mb = 4096;
  std::int64_t min_free_mb = 512;
  bool outputs = true;  // also /pose, /tf, /doa/factor, /status
  // Bounded queues from the reader threads to the recording thread (a full queue drops the
  // newest and counts it; the readers never wait).
  std::int64_t lidar_queue = 256;  // serial reads (4 kB slots)
  std::int64_t can_queue = 4096;   // CAN frames

  friend bool operator==(const RecordConfig&, const RecordConfig&) = default;
};

void ReadRecordConfig(ConfigTable& table, RecordConfig& config);

}  // namespace doa::daemon
