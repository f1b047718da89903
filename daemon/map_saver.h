// The I/O thread's map saves (daemon/README.md, "Map saves"): the periodic save of the run (map
// generation, trajectory, resume state) and the control socket's `save-map PATH` requests, both
// answered from the SLAM thread's snapshots and written on the disk thread, with the counters
// the status line reports. Requests are refused (with a one-line reason) above a rate, above a
// number pending, or for a path outside the state directory.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.h"
#include "daemon/control_server.h"
#include "daemon/disk_writer.h"
#include "daemon/map_store.h"
#include "daemon/slam_worker.h"

namespace doa::daemon {

struct MapSaverOptions {
  std::string state_dir;  // save-map paths resolve inside it
  std::string run_dir;    // the periodic save's trajectory.tum and resume.state go here
  bool write_trajectory = true;
  double save_map_min_interval_s = 1.0;
  std::size_t max_pending_saves = 4;
};

class MapSaver {
 public:
  using ClientId = ControlServer::ClientId;
  // Sends a request's late reply ("ok saved=..." or "error ...") to its client.
  using ReplyFn = std::function<void(ClientId, std::string_view)>;

  MapSaver(MapSaverOptions options, MapStore& store, DiskWriter& disk, ReplyFn reply);

  // `save-map PATH`: the error reply now, or nullopt once queued. `request_snapshot` is called
  // only for an accepted request: the snapshot request it waits for (0: the next snapshot).
  std::optional<std::string> Request(ClientId client, const std::string& path, std::int64_t now_ns,
                                     const std::function<std::uint64_t()>& request_snapshot);
  // The periodic save waits for the snapshot answering `request`; one at a time.
  bool periodic_pending() const { return periodic_request_ != 0; }
  void RequestPeriodic(std::uint64_t request) { periodic_request_ = request; }

  // Hands `snapshot` to the saves waiting for it (disk jobs).
  void Serve(const std::shared_ptr<const MapSnapshot>& snapshot);
  // Takes the finished disk jobs: counters, log, the requests' replies.
  void CollectDone();
  // Shutdown: every waiting request gets `snapshot` (the periodic save is the caller's, with
  // SaveFinal), then waits for the disk thread and collects.
  void Flush(const std::shared_ptr<const MapSnapshot>& snapshot);
  // The run's save on this thread (at exit), counted like a periodic one when it worked.
  Status SaveFinal(const MapSnapshot& snapshot);

  std::uint64_t maps_saved() const { return maps_saved_; }
  std::uint64_t map_generation() const { return map_generation_; }
  std::uint64_t save_failures() const { return save_failures_; }
  std::uint64_t saves_skipped() const { return saves_skipped_; }
  std::uint64_t save_map_refused() const { return save_map_refused_; }

 private:
  struct SaveRequest {
    ClientId client = 0;
    std::string path;  // the resolved stem inside the state directory
    std::uint64_t request = 0;
    std::uint64_t ticket = 0;  // the disk job, once submitted
  };
  static constexpr std::uint64_t kAnswered = ~std::uint64_t{0};

  // The periodic save of this run: map generation, trajectory, resume state.
  Status SaveRun(const MapSnapshot& snapshot);

  MapSaverOptions options_;
  MapStore& store_;
  DiskWriter& disk_;
  ReplyFn reply_;
  std::vector<SaveRequest> requests_;
  std::uint64_t periodic_request_ = 0;  // 0: none outstanding
  std::uint64_t periodic_ticket_ = 0;   // the periodic save being written, 0: none
  std::uint64_t maps_saved_ = 0;
  std::uint64_t map_generation_ = 0;
  std::uint64_t save_failures_ = 0;
  std::uint64_t saves_skipped_ = 0;     // periodic saves skipped: the previous one still writing
  std::uint64_t save_map_refused_ = 0;  // rate limit, pending bound, path outside the state dir
  std::int64_t last_request_ns_ = 0;
  std::string last_save_error_;
};

// Error replies are free text on one line.
std::string OneLine(std::string text);

}  // namespace doa::daemon
