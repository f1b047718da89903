#include "daemon/record/record_config.h"

#include "daemon/config_table.h"

namespace doa::daemon {

void ReadRecordConfig(ConfigTable& t, RecordConfig& c) {
  t.Bool("enabled", c.enabled);
  t.String("directory", c.directory);
  t.String("file_prefix", c.file_prefix);
  if (c.file_prefix.empty() || c.file_prefix.find('/') != std::string::npos) {
    t.Fail("file_prefix", "must be a plain file name part without '/'");
  }
  t.Choice("compression", c.compression, {"zstd", "none"});
  t.Double("chunk_period_s", c.chunk_period_s, 0.05, 60.0);
  t.Int("chunk_kb", c.chunk_kb, 16, 65536);
  t.Int("max_file_mb", c.max_file_mb, 1, 1 << 20);
  t.Double("max_file_s", c.max_file_s, 1.0, 7.0 * 86400.0);
  t.Int("max_total_mb", c.max_total_mb, 1, 1 << 30);
  t.Int("min_free_mb", c.min_free_mb, 0, 1 << 30);
  if (c.max_total_mb < c.max_file_mb) t.Fail("max_total_mb", "must be at least max_file_mb");
  t.Bool("outputs", c.outputs);
  t.Int("lidar_queue", c.lidar_queue, 4, 1 << 16);
  t.Int("can_queue", c.can_queue, 16, 1 << 20);
}

}  // namespace doa::daemon
