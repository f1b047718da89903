// Where CAN frames come from: a SocketCAN socket (CAN_RAW) on the robot or in the emulated
// board, or a can-utils candump log for replays. Frames are stamped on receipt
// (CLOCK_MONOTONIC ns) or carry the log's stamps; RequestShutdown() makes a blocked Next()
// return promptly.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "common/result.h"
#include "drivers/can_odom/can_frame.h"

namespace doa::can_odom {

enum class ReadStatus : std::uint8_t {
  kFrame,        // `frame` holds the next frame
  kTimeout,      // no frame within the timeout
  kEndOfStream,  // the log ended; later calls repeat it
  kShutdown,     // RequestShutdown() was called; later calls repeat it
};

struct FrameSourceStats {
  std::uint64_t frames = 0;        // frames delivered
  std::uint64_t skipped = 0;       // malformed or unsupported input skipped (log lines, ...)
  std::uint64_t kernel_drops = 0;  // frames the kernel dropped (SocketCAN receive overflow)
};

class CanFrameSource {
 public:
  virtual ~CanFrameSource() = default;

  // Waits at most `timeout` for the next frame and stores it in `frame`. Errors are values with
  // a message naming the interface or file and line. Never allocates on success.
  virtual Result<ReadStatus> Next(CanFrame& frame, std::chrono::milliseconds timeout) = 0;

  // Makes a blocked and every later Next() return kShutdown promptly. Thread-safe and
  // async-signal-safe.
  virtual void RequestShutdown() = 0;

  virtual FrameSourceStats stats() const = 0;
  virtual std::string Describe() const = 0;
};

}  // namespace doa::can_odom
