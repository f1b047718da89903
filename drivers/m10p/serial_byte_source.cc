#include "drivers/m10p/serial_byte_source.h"

#include <libserialport.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/monotonic_clock.h"

namespace doa::m10p {
namespace {

// libserialport keeps an OS message only after SP_ERR_FAIL; other codes get a fixed text.
std::string LibraryError(sp_return code) {
  switch (code) {
    case SP_ERR_ARG:
      return "invalid argument";
    case SP_ERR_MEM:
      return "out of memory";
    case SP_ERR_SUPP:
      return "not supported by this device or OS";
    case SP_ERR_FAIL: {
      char* message = sp_last_error_message();
      std::string text = message != nullptr ? message : "unknown failure";
      sp_free_error_message(message);
      while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
      return text;
    }
    default:
      return "error " + std::to_string(static_cast<int>(code));
  }
}

}  // namespace

SerialByteSource::SerialByteSource(const SerialPortOptions& options)
    : options_(options), backoff_(options.reopen_initial_backoff) {}

SerialByteSource::~SerialByteSource() { ClosePort(); }

std::string SerialByteSource::Describe() const {
  return "serial " + options_.port_name + " @" + std::to_string(options_.baud) + " 8N1" +
         (port_ == nullptr ? " (not connected: retrying)" : "");
}

Result<std::unique_ptr<SerialByteSource>> SerialByteSource::Open(const SerialPortOptions& options) {
  std::unique_ptr<SerialByteSource> source(new SerialByteSource(options));
  if (!source->wakeup_.ok()) return Error{"eventfd: " + std::string(std::strerror(errno))};
  Status opened = source->OpenPort();
  if (!opened.ok()) {
    if (!options.wait_for_port) return opened.error();
    source->next_reopen_ns_ = MonotonicNowNs() + source->backoff_.count() * 1'000'000;
  }
  return source;
}

Status SerialByteSource::OpenPort() {
  const std::string& name = options_.port_name;
  sp_port* port = nullptr;
  sp_return rc = sp_get_port_by_name(name.c_str(), &port);
  if (rc != SP_OK) return Error{"cannot find serial port " + name + ": " + LibraryError(rc)};
  rc = sp_open(port, SP_MODE_READ_WRITE);
  if (rc != SP_OK) {
    const std::string why = LibraryError(rc);
    sp_free_port(port);
    return Error{"cannot open serial port " + name + ": " + why};
  }
  auto fail = [&](const char* what, sp_return code) -> Status {
    const std::string why = LibraryError(code);
    sp_close(port);
    sp_free_port(port);
    return Error{"cannot configure serial port " + name + " (" + what + "): " + why};
  };
  if ((rc = sp_set_baudrate(port, options_.baud)) != SP_OK) return fail("baud rate", rc);
  if ((rc = sp_set_bits(port, 8)) != SP_OK) return fail("8 data bits", rc);
  if ((rc = sp_set_parity(port, SP_PARITY_NONE)) != SP_OK) return fail("no parity", rc);
  if ((rc = sp_set_stopbits(port, 1)) != SP_OK) return fail("1 stop bit", rc);
  if ((rc = sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE)) != SP_OK) {
    return fail("no flow control", rc);
  }
  int fd = -1;
  if ((rc = sp_get_port_handle(port, &fd)) != SP_OK || fd < 0) return fail("port handle", rc);
  // Bytes that arrived between open() and raw mode went through the cooked line discipline
  // (and were echoed back to the lidar): drop them and the echo not yet sent; the decoder
  // resynchronises on the next packet header.
  if ((rc = sp_flush(port, SP_BUF_BOTH)) != SP_OK) return fail("flush", rc);
  port_ = port;
  fd_ = fd;
  backoff_ = options_.reopen_initial_backoff;
  empty_reads_in_a_row_ = 0;
  return Status::Ok();
}

void SerialByteSource::ClosePort() {
  if (port_ == nullptr) return;
  sp_close(port_);
  sp_free_port(port_);
  port_ = nullptr;
  fd_ = -1;
}

Error SerialByteSource::Disconnect(const std::string& why) {
  ClosePort();
  ++stats_.disconnects;
  backoff_ = options_.reopen_initial_backoff;
  next_reopen_ns_ = MonotonicNowNs() + backoff_.count() * 1'000'000;
  return Error{"serial port " + options_.port_name + " lost (" + why + "); reopening every " +
               std::to_string(options_.reopen_initial_backoff.count()) + ".." +
               std::to_string(options_.reopen_max_backoff.count()) + " ms"};
}

Result<ByteRead> SerialByteSource::Read(std::span<std::uint8_t> buffer,
                                        std::chrono::milliseconds timeout) {
  if (wakeup_.signalled()) return ByteRead{ReadStatus::kShutdown, 0, MonotonicNowNs()};
  if (buffer.empty()) return Error{Describe() + ": Read() needs a non-empty buffer"};
  if (port_ == nullptr) {
    // Reconnecting: wait for the next attempt (or the timeout), then try once.
    const std::int64_t wait_ns = next_reopen_ns_ - MonotonicNowNs();
    if (wait_ns > 0) {
      const auto wait_ms = std::min<std::int64_t>((wait_ns + 999'999) / 1'000'000, timeout.count());
      if (io::WaitForFd(-1, POLLIN, wakeup_, std::chrono::milliseconds(wait_ms)).result ==
          io::WaitResult::kWoken) {
        return ByteRead{ReadStatus::kShutdown, 0, MonotonicNowNs()};
      }
      if (MonotonicNowNs() < next_reopen_ns_) {
        return ByteRead{ReadStatus::kTimeout, 0, MonotonicNowNs()};
      }
    }
    ++stats_.reopen_attempts;
    if (!OpenPort().ok()) {
      backoff_ = std::min(backoff_ * 2, options_.reopen_max_backoff);
      next_reopen_ns_ = MonotonicNowNs() + backoff_.count() * 1'000'000;
      return ByteRead{ReadStatus::kTimeout, 0, MonotonicNowNs()};
    }
    ++stats_.reopens;
    return ByteRead{ReadStatus::kTimeout, 0, MonotonicNowNs()};
  }
  const io::WaitOutcome wait = io::WaitForFd(fd_, POLLIN, wakeup_, timeout);
  switch (wait.result) {
    case io::WaitResult::kWoken:
      return ByteRead{ReadStatus::kShutdown, 0, MonotonicNowNs()};
    case io::WaitResult::kTimeout:
      return ByteRead{ReadStatus::kTimeout, 0, MonotonicNowNs()};
    case io::WaitResult::kError:
      return Disconnect(std::string("poll: ") + std::strerror(wait.error));
    case io::WaitResult::kHangup:
      return Disconnect("hang-up");
    case io::WaitResult::kReady:
      break;
  }
  const int n = sp_nonblocking_read(port_, buffer.data(), buffer.size());
  const std::int64_t stamp_ns = MonotonicNowNs();  // right after the read, before parsing
  if (n > 0) {
    stats_.bytes += static_cast<std::uint64_t>(n);
    empty_reads_in_a_row_ = 0;
    return ByteRead{ReadStatus::kData, static_cast<std::size_t>(n), stamp_ns};
  }
  if (n < 0) return Disconnect(LibraryError(static_cast<sp_return>(n)));
  // Readable with nothing to read: a vanished USB adapter (its tty is hung up: POLLHUP comes
  // with it), or a spurious wake-up, which closing and reopening would turn into lost scans.
  // Without a hang-up only a run of them over ~0.1 s (each followed by a 10 ms pause, so a port
  // that stays readable does not spin) counts as the device gone.
  constexpr int kEmptyReadsMeaningGone = 10;
  constexpr std::chrono::milliseconds kEmptyReadPause{10};
  if (wait.hangup) return Disconnect("hang-up");
  ++stats_.empty_reads;
  if (++empty_reads_in_a_row_ >= kEmptyReadsMeaningGone) {
    return Disconnect("readable but no data for 0.1 s: device gone");
  }
  if (io::WaitForFd(-1, POLLIN, wakeup_, kEmptyReadPause).result == io::WaitResult::kWoken) {
    return ByteRead{ReadStatus::kShutdown, 0, MonotonicNowNs()};
  }
  return ByteRead{ReadStatus::kTimeout, 0, stamp_ns};
}

Status SerialByteSource::Write(std::span<const std::uint8_t> bytes) {
  if (port_ == nullptr) return Error{Describe() + ": not connected"};
  const int n = sp_blocking_write(port_, bytes.data(), bytes.size(), 100);
  if (n < 0)
    return Error{Describe() + ": write failed: " + LibraryError(static_cast<sp_return>(n))};
  if (static_cast<std::size_t>(n) != bytes.size()) {
    return Error{Describe() + ": write timed out after " + std::to_string(n) + " of " +
                 std::to_string(bytes.size()) + " bytes"};
  }
  return Status::Ok();
}

}  // namespace doa::m10p
