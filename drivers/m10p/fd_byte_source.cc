#include "drivers/m10p/fd_byte_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "common/monotonic_clock.h"

namespace doa::m10p {
namespace {

Error SystemError(const std::string& what) { return Error{what + ": " + std::strerror(errno)}; }

}  // namespace

Status ConfigureRawTty(int fd, const std::string& name) {
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) return SystemError("tcgetattr " + name);
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;  // poll() decides when to read; read returns what is there
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, B500000) != 0 || ::cfsetospeed(&tio, B500000) != 0) {
    return SystemError("cfsetspeed 500000 " + name);
  }
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) return SystemError("tcsetattr " + name);
  return Status::Ok();
}

Result<PtyPair> OpenPtyPair() {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master < 0) return SystemError("posix_openpt");
  char name[128];
  if (::grantpt(master) != 0 || ::unlockpt(master) != 0 ||
      ::ptsname_r(master, name, sizeof name) != 0) {
    Error error = SystemError("grantpt/unlockpt/ptsname");
    ::close(master);
    return error;
  }
  return PtyPair{master, name};
}

FdByteSource::FdByteSource(int fd, std::string name, bool owns_fd)
    : fd_(fd), name_(std::move(name)), owns_fd_(owns_fd) {}

FdByteSource::~FdByteSource() {
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
}

Result<std::unique_ptr<FdByteSource>> FdByteSource::Open(const std::string& path,
                                                         const FdSourceOptions& options) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return SystemError("cannot open byte source " + path);
  // Terminals are opened read-write so commands can be sent; files and FIFOs read-only.
  const bool is_char_device = S_ISCHR(info.st_mode);
  const int flags = (is_char_device ? O_RDWR | O_NOCTTY : O_RDONLY) | O_NONBLOCK | O_CLOEXEC;
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) return SystemError("cannot open byte source " + path);
  FdSourceOptions owned = options;
  owned.take_ownership = true;
  return Adopt(fd, path, owned);
}

Result<std::unique_ptr<FdByteSource>> FdByteSource::Adopt(int fd, std::string name,
                                                          const FdSourceOptions& options) {
  auto fail = [&](Error error) -> Result<std::unique_ptr<FdByteSource>> {
    if (options.take_ownership) ::close(fd);
    return error;
  };
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0) {
    return fail(SystemError("cannot make " + name + " non-blocking"));
  }
  if (options.configure_tty && ::isatty(fd) == 1) {
    Status configured = ConfigureRawTty(fd, name);
    if (!configured.ok()) return fail(configured.error());
  }
  std::unique_ptr<FdByteSource> source(
      new FdByteSource(fd, std::move(name), options.take_ownership));
  if (!source->wakeup_.ok()) {
    return Error{"eventfd for " + source->name_ + ": " + std::strerror(errno)};
  }
  return source;
}

Result<ByteRead> FdByteSource::Read(std::span<std::uint8_t> buffer,
                                    std::chrono::milliseconds timeout) {
  if (wakeup_.signalled()) return ByteRead{ReadStatus::kShutdown, 0, MonotonicNowNs()};
  if (end_of_stream_) return ByteRead{ReadStatus::kEndOfStream, 0, MonotonicNowNs()};
  if (buffer.empty()) return Error{name_ + ": Read() needs a non-empty buffer"};
  const std::int64_t deadline_ns = MonotonicNowNs() + timeout.count() * 1'000'000;
  while (true) {
    const std::int64_t left_ms = (deadline_ns - MonotonicNowNs()) / 1'000'000;
    const io::WaitOutcome wait =
        io::WaitForFd(fd_, POLLIN, wakeup_, std::chrono::milliseconds(left_ms > 0 ? left_ms : 0));
    switch (wait.result) {
      case io::WaitResult::kWoken:
        return ByteRead{ReadStatus::kShutdown, 0, MonotonicNowNs()};
      case io::WaitResult::kTimeout:
        return ByteRead{ReadStatus::kTimeout, 0, MonotonicNowNs()};
      case io::WaitResult::kError:
        return Error{"poll " + name_ + ": " + std::strerror(wait.error)};
      case io::WaitResult::kReady:
      case io::WaitResult::kHangup:
        break;  // read() tells data from end of stream
    }
    const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
    const std::int64_t stamp_ns = MonotonicNowNs();  // right after the read, before parsing
    if (n > 0) {
      bytes_read_ += static_cast<std::uint64_t>(n);
      return ByteRead{ReadStatus::kData, static_cast<std::size_t>(n), stamp_ns};
    }
    if (n == 0 || errno == EIO) {
      // EOF of a pipe/file, or EIO: the pty master side was closed (hang-up).
      end_of_stream_ = true;
      return ByteRead{ReadStatus::kEndOfStream, 0, stamp_ns};
    }
    if (errno == EAGAIN || errno == EINTR) {
      if (MonotonicNowNs() >= deadline_ns) return ByteRead{ReadStatus::kTimeout, 0, stamp_ns};
      continue;
    }
    return Error{"read " + name_ + ": " + std::strerror(errno)};
  }
}

Status FdByteSource::Write(std::span<const std::uint8_t> bytes) {
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + written, bytes.size() - written);
    if (n > 0) {
      written += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) {
      const io::WaitOutcome wait =
          io::WaitForFd(fd_, POLLOUT, wakeup_, std::chrono::milliseconds(100));
      if (wait.result == io::WaitResult::kReady) continue;
      return Error{"write " + name_ + ": the device did not accept the bytes within 100 ms"};
    }
    return SystemError("write " + name_);
  }
  return Status::Ok();
}

}  // namespace doa::m10p
