// What each thread reports about itself, and the I/O thread's view of it: per-input rates,
// drop and error counters, age of the last sample, factor a and Neff, and the degraded states
// (lidar silent -> odometry-only pose; odometry silent -> scans held) with their transitions.
//
// Every counter has a single writer (the thread that owns the block) which updates it with a
// relaxed load + store, so there is no read-modify-write on the real-time paths; the I/O thread
// reads with relaxed loads. Ages are measured on CLOCK_MONOTONIC at the time of handling, so
// they mean the same in a replay as on the robot.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>

namespace doa::daemon {

class Counter {
 public:
  void Add(std::uint64_t n = 1) {
    value_.store(value_.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
  }
  void Set(std::uint64_t n) { value_.store(n, std::memory_order_relaxed); }
  std::uint64_t Get() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> value_{0};
};

// A double or int64 published by one thread (Neff, a, a stamp).
template <class T>
class Gauge {
 public:
  void Set(T value) { value_.store(value, std::memory_order_relaxed); }
  T Get() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<T> value_{};
};

struct LidarHealth {
  Counter bytes;
  Counter scans;            // complete revolutions handed to the SLAM thread
  Counter parse_errors;     // resynchronisations of the M10P parser (bad length, tail, garbage)
  Counter discarded_bytes;  // bytes the parser threw away while resynchronising
  Counter short_scans;      // fragments too short to be a scan (start-up, around a dropout)
  Counter gaps;             // revolutions cut short by a silence > max_packet_gap (or a stamp
                            // regression): the assembler emits what it had as its own scan
  Counter restamped;        // revolutions read out of a backlog whose stamps were moved earlier
                            // by more than 1 ms (drivers/m10p/backlog_restamper.h)
  Gauge<std::int64_t> restamp_max_ns;  // the largest such move
  Counter read_errors;                 // failed reads / reopen attempts of the port
  Counter scan_drops;                  // revolutions lost to a full queue (copied from the queue)
  Gauge<std::int64_t> last_scan_wall_ns;  // 0: none yet
  Counter heartbeat;                      // loop iterations: the watchdog checks it moves
};

struct OdometryHealth {
  Counter frames;         // CAN frames read
  Counter samples;        // odometry samples produced (0x311)
  Counter decode_errors;  // malformed frames (DLC, ...)
  Counter rejected;       // implausible jumps or stamps going backwards
  Counter read_errors;
  Counter sample_drops;  // samples lost to a full queue
  Gauge<std::int64_t> last_sample_wall_ns;
  Counter heartbeat;
};

struct SlamHealth {
  Counter scans_processed;  // readings given to the filter
  Counter updates;          // readings that triggered a filter update
  Counter resamples;
  Counter dropped_late;     // odometry never arrived within max_odometry_wait_s
  Counter dropped_too_old;  // scan older than the odometry history
  Counter extrapolated;     // processed with extrapolated odometry ("extrapolate" policy)
  Gauge<double> factor;     // a of the last update
  Gauge<double> neff;       // Neff of the last update
  Gauge<double> update_ms;  // duration of the last update
  Gauge<double> update_ms_max;
  Gauge<std::int64_t> last_update_wall_ns;
  Gauge<std::int64_t> last_scan_wall_ns;  // last reading processed
  Gauge<std::int64_t> held_scans;         // scans waiting for odometry now
  Counter heartbeat;
};

struct Health {
  LidarHealth lidar;
  OdometryHealth odometry;
  SlamHealth slam;
};

// Per-input state the status reports.
enum class InputState : std::uint8_t { kWaiting, kOk, kSilent };
const char* InputStateName(InputState state);

// Computes rates and states from the counters at each status tick (I/O thread only).
class HealthTracker {
 public:
  // Before its first sample an input is "waiting"; it turns "silent" when nothing arrived for
  // its silence time (counted from `start_wall_ns` until the first sample).
  HealthTracker(double lidar_silence_s, double odometry_silence_s, std::int64_t start_wall_ns);

  struct Transition {
    bool lidar_changed = false;
    bool odometry_changed = false;
  };
  // Updates the states every call and the rates when a second has passed since the last.
  Transition Update(const Health& health, std::int64_t now_wall_ns);

  InputState lidar_state() const { return lidar_state_; }
  InputState odometry_state() const { return odometry_state_; }
  double lidar_scan_rate_hz() const { return lidar_rate_hz_; }
  double odometry_rate_hz() const { return odometry_rate_hz_; }
  double update_rate_hz() const { return update_rate_hz_; }

  // The `status` line: "status state=... lidar=... lidar_hz=... ..." (daemon/README.md).
  std::string StatusLine(const Health& health, std::int64_t now_wall_ns,
                         std::string_view overall_state) const;

 private:
  std::int64_t start_wall_ns_;
  std::int64_t lidar_silence_ns_;
  std::int64_t odometry_silence_ns_;
  InputState lidar_state_ = InputState::kWaiting;
  InputState odometry_state_ = InputState::kWaiting;
  std::int64_t rate_window_start_ns_ = 0;
  std::uint64_t scans_at_start_ = 0;
  std::uint64_t samples_at_start_ = 0;
  std::uint64_t updates_at_start_ = 0;
  double lidar_rate_hz_ = 0.0;
  double odometry_rate_hz_ = 0.0;
  double update_rate_hz_ = 0.0;
};

}  // namespace doa::daemon
