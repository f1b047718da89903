#include "daemon/liveview/liveview_config.h"

#include "daemon/config_table.h"

namespace doa::daemon {

void ReadLiveViewConfig(ConfigTable& t, LiveViewConfig& c) {
  t.Bool("enabled", c.enabled);
  t.String("bind_address", c.bind_address);
  if (c.bind_address.empty()) t.Fail("bind_address", "must be an IP address");
  t.Int("port", c.port, 0, 65535);
  t.Int("max_clients", c.max_clients, 1, 64);
  t.Bool("status_page", c.status_page);
  t.Int("client_queue_kb", c.client_queue_kb, 64, 1 << 20);
  t.Int("max_request_kb", c.max_request_kb, 1, 1024);
  t.Double("map_period_s", c.map_period_s, 0.1, 3600.0);
  t.Int("max_map_cells", c.max_map_cells, 10'000, 100'000'000);
  t.Double("scan_rate_hz", c.scan_rate_hz, 0.1, 100.0);
  t.Double("pose_rate_hz", c.pose_rate_hz, 0.1, 1000.0);
}

}  // namespace doa::daemon
