// A ByteSource over a plain file descriptor: a pipe, a pseudo-terminal (libserialport 0.1.1
// cannot open one), a character device, or a regular file read as fast as possible. A tty is
// put in raw mode at 500000 baud 8N1 without flow control (on a pty the rate is nominal; raw
// mode is what matters: no echo, no CR/LF mapping, no XON/XOFF eating 0x11/0x13 bytes).
#pragma once

#include <memory>
#include <string>

#include "common/wakeup_event.h"
#include "drivers/m10p/byte_source.h"

namespace doa::m10p {

struct FdSourceOptions {
  bool configure_tty = true;   // raw 500000 8N1 when the fd is a terminal
  bool take_ownership = true;  // Adopt(): close the fd in the destructor
};

class FdByteSource final : public ByteSource {
 public:
  // Opens a path (pty slave such as /dev/pts/3, FIFO, regular file, tty device).
  static Result<std::unique_ptr<FdByteSource>> Open(const std::string& path,
                                                    const FdSourceOptions& options = {});
  // Wraps an already open fd (e.g. the read end of a pipe). It is made non-blocking.
  static Result<std::unique_ptr<FdByteSource>> Adopt(int fd, std::string name,
                                                     const FdSourceOptions& options = {});
  ~FdByteSource() override;

  Result<ByteRead> Read(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) override;
  void RequestShutdown() override { wakeup_.Signal(); }
  Status Write(std::span<const std::uint8_t> bytes) override;
  std::string Describe() const override { return "fd " + name_; }

  int fd() const { return fd_; }
  std::uint64_t bytes_read() const { return bytes_read_; }

 private:
  FdByteSource(int fd, std::string name, bool owns_fd);

  int fd_;
  std::string name_;
  bool owns_fd_;
  bool end_of_stream_ = false;
  std::uint64_t bytes_read_ = 0;
  io::WakeupEvent wakeup_;
};

// Puts a terminal fd in raw mode, 500000 baud (B500000), 8 data bits, no parity, 1 stop bit,
// no hardware or software flow control, reads returning whatever is available.
Status ConfigureRawTty(int fd, const std::string& name);

// A pseudo-terminal pair for tests and desk replays: write M10P bytes to `master_fd`, open
// `slave_path` with FdByteSource (or point the daemon at it).
struct PtyPair {
  int master_fd = -1;
  std::string slave_path;
};
Result<PtyPair> OpenPtyPair();

}  // namespace doa::m10p
