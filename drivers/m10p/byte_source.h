// Where the lidar's bytes come from: a serial port (libserialport), a pipe/pty/file descriptor,
// or a recorded replay. Every read is stamped with CLOCK_MONOTONIC right after it returns (a
// replay may stamp with its recorded clock instead), and RequestShutdown() makes a blocked
// Read() return promptly so the lidar thread can exit.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "common/result.h"

namespace doa::m10p {

enum class ReadStatus : std::uint8_t {
  kData,         // `bytes` > 0 bytes were stored
  kTimeout,      // nothing arrived within the timeout (or the source is reconnecting)
  kEndOfStream,  // the file/pipe/replay ended or the pty was hung up; later reads repeat it
  kShutdown,     // RequestShutdown() was called; later reads repeat it
};

struct ByteRead {
  ReadStatus status = ReadStatus::kTimeout;
  std::size_t bytes = 0;
  // Time at which the LAST of these bytes had arrived: CLOCK_MONOTONIC ns taken right after the
  // read returned, or the replay index's stamp for replayed bytes.
  std::int64_t stamp_ns = 0;
};

class ByteSource {
 public:
  virtual ~ByteSource() = default;

  // Reads up to buffer.size() bytes into `buffer`, waiting at most `timeout`. Errors are
  // values (e.g. the device vanished); a source that reconnects keeps accepting Read() calls
  // after an error. Never allocates on success.
  virtual Result<ByteRead> Read(std::span<std::uint8_t> buffer,
                                std::chrono::milliseconds timeout) = 0;

  // Makes a blocked and every later Read() return kShutdown promptly. Thread-safe and
  // async-signal-safe (it only writes to an eventfd).
  virtual void RequestShutdown() = 0;

  // Sends bytes to the device (e.g. m10p::EncodeCommand frames). Sources that cannot send
  // (files, replays) return an error.
  virtual Status Write(std::span<const std::uint8_t> bytes) {
    static_cast<void>(bytes);
    return Error{Describe() + ": this byte source cannot send"};
  }

  // Human-readable name for logs, e.g. "serial /dev/ttyUSB0 @500000".
  virtual std::string Describe() const = 0;
};

}  // namespace doa::m10p
