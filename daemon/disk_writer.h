// The daemon's disk thread: map saves, trajectories, resume states and status lines are written
// here, so the I/O thread, which answers clients and pings systemd's watchdog, never waits on a
// disk (an fsync on an SD card can take seconds; a full disk fails slowly). Jobs queue up to a
// bound; their results come back to the I/O thread through TakeDone().
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/result.h"

namespace doa::daemon {

class DiskWriter {
 public:
  using Job = std::function<Result<std::string>()>;
  struct Done {
    std::uint64_t ticket = 0;
    Result<std::string> result = std::string();
  };

  explicit DiskWriter(std::size_t max_jobs);
  ~DiskWriter();  // finishes the queued jobs, then joins
  DiskWriter(const DiskWriter&) = delete;
  DiskWriter& operator=(const DiskWriter&) = delete;

  // A ticket, or nullopt when max_jobs jobs are already waiting or running.
  std::optional<std::uint64_t> Submit(Job job);
  // Appends a line to a file without waiting (status.log); dropped (counted) if the writer is
  // more than 64 kB behind.
  void AppendLine(const std::string& path, const std::string& line);
  std::vector<Done> TakeDone();
  // Blocks until every submitted job has finished (shutdown).
  void WaitIdle();

  std::uint64_t lines_dropped() const;

 private:
  void Run();

  const std::size_t max_jobs_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;
  std::deque<std::pair<std::uint64_t, Job>> jobs_;
  bool busy_ = false;
  std::string lines_path_;
  std::string lines_;
  std::uint64_t lines_dropped_ = 0;
  std::vector<Done> done_;
  std::uint64_t next_ticket_ = 1;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace doa::daemon
