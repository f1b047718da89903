// The lidar's serial port on the robot through libserialport: opened by name (/dev/ttyUSB0,
// /dev/ttyAMA0, /dev/lidar), 500000 baud 8N1, no flow control; reads poll the port's own fd
// together with a shutdown eventfd so RequestShutdown() is prompt; when the device vanishes
// (USB unplug) Read() reports it once as an error and the source reopens it with exponential
// back-off, answering kTimeout meanwhile. libserialport 0.1.1 cannot open a pseudo-terminal:
// use FdByteSource for ptys.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "common/wakeup_event.h"
#include "drivers/m10p/byte_source.h"

struct sp_port;

namespace doa::m10p {

struct SerialPortOptions {
  std::string port_name = "/dev/ttyUSB0";
  int baud = 500000;
  std::chrono::milliseconds reopen_initial_backoff{100};
  std::chrono::milliseconds reopen_max_backoff{2000};
  // A port missing at Open() (the adapter not plugged in yet) is not an error: the source
  // starts disconnected and keeps trying, as after an unplug.
  bool wait_for_port = false;
};

struct SerialPortStats {
  std::uint64_t bytes = 0;
  std::uint64_t disconnects = 0;  // the device vanished or failed
  std::uint64_t reopen_attempts = 0;
  std::uint64_t reopens = 0;  // successful reopens after a disconnect
  // poll() said readable, the read returned nothing and no hang-up came with it: not a
  // disconnect on its own (a vanished USB adapter's tty reports the hang-up with it).
  std::uint64_t empty_reads = 0;
};

class SerialByteSource final : public ByteSource {
 public:
  // Fails with a clear message when the port cannot be opened and configured now (the caller
  // decides whether to retry start-up); later disconnects are handled inside Read().
  static Result<std::unique_ptr<SerialByteSource>> Open(const SerialPortOptions& options);
  ~SerialByteSource() override;

  Result<ByteRead> Read(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) override;
  void RequestShutdown() override { wakeup_.Signal(); }
  Status Write(std::span<const std::uint8_t> bytes) override;
  std::string Describe() const override;

  bool connected() const { return port_ != nullptr; }
  const SerialPortStats& stats() const { return stats_; }

 private:
  explicit SerialByteSource(const SerialPortOptions& options);
  Status OpenPort();
  void ClosePort();
  // Closes after a failure and schedules the first reopen.
  Error Disconnect(const std::string& why);

  SerialPortOptions options_;
  sp_port* port_ = nullptr;
  int fd_ = -1;
  std::int64_t next_reopen_ns_ = 0;
  std::chrono::milliseconds backoff_;
  int empty_reads_in_a_row_ = 0;
  SerialPortStats stats_;
  io::WakeupEvent wakeup_;
};

}  // namespace doa::m10p
