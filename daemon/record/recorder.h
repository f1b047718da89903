// The [record] recorder: the raw M10P bytes and CAN frames the daemon received, stamped on
// receipt, and its outputs (pose, map→base_link, factor a, status) into MCAP files
// (mcap/robot_log.h), on a thread of its own. The reader threads and the SLAM thread only push
// into bounded drop-newest rings (counted when full); the recording thread writes a chunk at
// least every chunk_period_s, rotates files by size and age, deletes the oldest recordings
// beyond max_total_mb and pauses while the disk is nearly full. Close() (SIGTERM) drains the
// rings and finishes the file with its summary; after a SIGKILL the file reads up to its last
// chunk (mcap/mcap_reader.h).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "common/result.h"
#include "daemon/record/record_config.h"
#include "daemon/slam_observer.h"
#include "daemon/spsc_queue.h"
#include "drivers/can_odom/can_frame.h"
#include "drivers/can_odom/can_frame_source.h"
#include "drivers/m10p/byte_source.h"
#include "mcap/mcap_format.h"

namespace doa::daemon {

struct RecorderOptions {
  RecordConfig config;
  std::string directory;        // resolved (config.directory or state_dir/recordings)
  mcap::StringMap replay_meta;  // "doa.replay_meta" of every file
  std::string can_interface = "can0";
  // A lossless replay (--as-fast-as-possible): the producers wait for room instead of dropping,
  // so the recording holds every read and frame.
  bool lossless = false;
  std::function<void()> on_thread_start;  // first thing on the recording thread
};

// One serial read as the lidar thread hands it over (reads are at most 4 kB).
struct RecordedRead {
  static constexpr std::size_t kMaxBytes = 4096;
  std::int64_t stamp_ns = 0;
  std::uint32_t bytes = 0;
  std::array<std::uint8_t, kMaxBytes> data{};
};

class Recorder final : public SlamObserver {
 public:
  // Creates the folder, opens the first file and starts the recording thread.
  static Result<std::unique_ptr<Recorder>> Start(const RecorderOptions& options);
  ~Recorder() override;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Decorators for the daemon's inputs: every read / frame goes on to the reader unchanged and
  // a copy into the recorder's ring (never blocking).
  std::unique_ptr<m10p::ByteSource> WrapLidar(std::unique_ptr<m10p::ByteSource> source);
  std::unique_ptr<can_odom::CanFrameSource> WrapCan(
      std::unique_ptr<can_odom::CanFrameSource> source);

  // Lidar thread / CAN thread (through the decorators).
  void RecordRead(std::span<const std::uint8_t> bytes, std::int64_t stamp_ns);
  void RecordFrame(const can_odom::CanFrame& frame);
  // SLAM thread: the pose, factor a and Neff of each scan.
  void OnScan(const ScanOutcome& outcome, const LaserScan& scan,
              const slam::ParticleFilter& filter) override;
  // I/O thread: the status line (at [output] status_period_s) and the overall state.
  void RecordStatus(const std::string& line, bool degraded);

  // Drains the rings, finishes the current file, stops the thread. Idempotent.
  Status Close();

  // " record=on record_file=... record_files=N record_mb=X record_drops=N record_errors=N"
  std::string StatusFields() const;
  // The file being written (empty when none).
  std::string current_file() const;

 private:
  explicit Recorder(const RecorderOptions& options);
  class Writer;
  void Run();
  template <class Queue, class Item>
  void Push(Queue& queue, const Item& item);

  RecorderOptions options_;
  SpscQueue<RecordedRead, DropPolicy::kDropNewest> reads_;
  SpscQueue<can_odom::CanFrame, DropPolicy::kDropNewest> frames_;
  SpscQueue<ScanOutcome, DropPolicy::kDropNewest> outcomes_;
  RecordedRead outgoing_;  // the lidar thread's staging copy (4 kB: not on its stack)
  std::mutex status_mutex_;
  std::deque<std::pair<std::string, bool>> statuses_;
  std::uint64_t status_drops_ = 0;  // under status_mutex_
  std::unique_ptr<Writer> writer_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::atomic<bool> closed_{false};
};

}  // namespace doa::daemon
