// [liveview]: the Foxglove WebSocket live view and the status page (docs/daemon/live-view.md). Off
// by default. The reader is in liveview_config.cc.
#pragma once

#include <cstdint>
#include <string>

namespace doa::daemon {

class ConfigTable;

struct LiveViewConfig {
  bool enabled = false;
  // Only this machine by default; "0.0.0.0" serves every interface (the robot's network).
  std::string bind_address = "127.0.0.1";
  std::int64_t port = 8765;  // Foxglove's usual port; 0 = any free port (tests)
  std::int64_t max_clients = 4;
  bool status_page = true;  // serve the HTML status page on the same port
  // Per-client bound on queued outgoing bytes: beyond it a message for that client is dropped
  // (counted in status as liveview_drops), the daemon's memory stays bounded.
  std::int64_t client_queue_kb = 2048;
  // Largest client message accepted (a bigger one closes that connection).
  std::int64_t max_request_kb = 64;
  double map_period_s = 2.0;  // a new map at most this often (only while someone subscribes)
  std::int64_t max_map_cells = 1'000'000;  // larger maps are sent downsampled (max-pooled)
  double scan_rate_hz = 5.0;               // scans and particle clouds at most this often
  double pose_rate_hz = 20.0;  // odometry-rate poses at most this often (scan poses: all)

  friend bool operator==(const LiveViewConfig&, const LiveViewConfig&) = default;
};

void ReadLiveViewConfig(ConfigTable& table, LiveViewConfig& config);

}  // namespace doa::daemon
