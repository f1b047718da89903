#include "drivers/can_odom/socketcan_frame_source.h"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/monotonic_clock.h"

namespace doa::can_odom {
namespace {

std::string Errno() { return std::strerror(errno); }

// A kernel stamp older than this is taken for a wall-clock step (a Pi without RTC jumps by
// days when NTP first syncs) and replaced by the read time. Not shorter: a reader that stalled
// for over a second (seen on the emulated board under host load) would otherwise stamp its
// oldest frames at read time and the younger ones at their kernel stamps, so its stamps would
// run backwards and the odometry integrator would reject the younger frames (159 samples in
// one HIL run).
constexpr std::int64_t kMaxKernelStampAgeNs = 5'000'000'000;

std::int64_t RealtimeNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

// After a link error the thread waits this long before polling the socket again.
constexpr std::int64_t kErrorPauseNs = 100'000'000;

SocketCanFrameSource::SocketCanFrameSource(const SocketCanOptions& options)
    : options_(options), backoff_(options.reopen_initial_backoff) {}

SocketCanFrameSource::~SocketCanFrameSource() {
  if (fd_ >= 0) ::close(fd_);
}

Result<std::unique_ptr<SocketCanFrameSource>> SocketCanFrameSource::Open(
    const SocketCanOptions& options) {
  const std::string& name = options.interface_name;
  if (name.empty() || name.size() >= IFNAMSIZ)
    return Error{"bad CAN interface name `" + name + "`"};
  for (std::uint32_t id : options.standard_ids) {
    if (id > kMaxStandardId) return Error{"CAN filter id " + std::to_string(id) + " is not 11-bit"};
  }
  std::unique_ptr<SocketCanFrameSource> source(new SocketCanFrameSource(options));
  if (!source->wakeup_.ok()) return Error{"eventfd: " + Errno()};
  const Status connected = source->Connect();
  if (connected.ok()) return source;
  // No AF_CAN at all is permanent; a missing interface may appear later.
  if (!options.wait_for_interface || connected.error().message.rfind("no CAN interface", 0) != 0) {
    return connected.error();
  }
  source->next_reopen_ns_ = MonotonicNowNs() + source->backoff_.count() * 1'000'000;
  return source;
}

Status SocketCanFrameSource::Connect() {
  const std::string& name = options_.interface_name;
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    return Error{
        "SocketCAN is not available: socket(AF_CAN, SOCK_RAW, CAN_RAW) failed: " + Errno() +
        " (this kernel has no CAN support: load the can and can_raw modules, or replay "
        "a candump log instead)"};
  }
  auto fail = [fd](std::string message) -> Status {
    ::close(fd);
    return Error{std::move(message)};
  };
  const unsigned index = ::if_nametoindex(name.c_str());
  if (index == 0) return fail("no CAN interface " + name + ": " + Errno());

  // Kernel filters: exactly these standard data frames (no extended, no RTR).
  std::vector<can_filter> filters;
  for (std::uint32_t id : options_.standard_ids) {
    filters.push_back({id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
  }
  if (!filters.empty() &&
      ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0) {
    return fail("cannot set CAN filters on " + name + ": " + Errno());
  }
  const int on = 1;
  if (options_.kernel_timestamps &&
      ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0) {
    return fail("cannot enable SO_TIMESTAMPNS on " + name + ": " + Errno());
  }
  // The kernel's count of frames dropped for a full receive queue, delivered with each frame.
  static_cast<void>(::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on));

  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    return fail("cannot bind CAN socket to " + name + ": " + Errno());
  }
  fd_ = fd;
  last_drop_count_ = 0;
  backoff_ = options_.reopen_initial_backoff;
  return Status::Ok();
}

Error SocketCanFrameSource::Disconnect(const std::string& why) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  backoff_ = options_.reopen_initial_backoff;
  next_reopen_ns_ = MonotonicNowNs() + backoff_.count() * 1'000'000;
  return Error{"CAN interface " + options_.interface_name + " " + why + "; reopening every " +
               std::to_string(options_.reopen_initial_backoff.count()) + ".." +
               std::to_string(options_.reopen_max_backoff.count()) + " ms"};
}

bool SocketCanFrameSource::PauseUntil(std::int64_t until_ns, std::int64_t deadline_ns) {
  const std::int64_t wait_ns = std::min(until_ns, deadline_ns) - MonotonicNowNs();
  if (wait_ns <= 0) return !wakeup_.signalled();
  const io::WaitOutcome wait = io::WaitForFd(
      -1, POLLIN, wakeup_, std::chrono::milliseconds((wait_ns + 999'999) / 1'000'000));
  return wait.result != io::WaitResult::kWoken;
}

Result<ReadStatus> SocketCanFrameSource::Next(CanFrame& frame, std::chrono::milliseconds timeout) {
  const std::int64_t deadline_ns = MonotonicNowNs() + timeout.count() * 1'000'000;
  if (wakeup_.signalled()) return ReadStatus::kShutdown;
  if (fd_ < 0) {
    // Reconnecting: wait for the next attempt (within this call's timeout), then try once.
    if (!PauseUntil(next_reopen_ns_, deadline_ns)) return ReadStatus::kShutdown;
    if (MonotonicNowNs() < next_reopen_ns_) return ReadStatus::kTimeout;
    if (!Connect().ok()) {
      backoff_ = std::min(backoff_ * 2, options_.reopen_max_backoff);
      next_reopen_ns_ = MonotonicNowNs() + backoff_.count() * 1'000'000;
      return ReadStatus::kTimeout;
    }
    ++link_stats_.reopens;
  }
  // After a link error: pause instead of polling a socket that may fail again at once.
  if (quiet_until_ns_ > 0) {
    if (!PauseUntil(quiet_until_ns_, deadline_ns)) return ReadStatus::kShutdown;
    if (MonotonicNowNs() < quiet_until_ns_) return ReadStatus::kTimeout;
    quiet_until_ns_ = 0;
  }
  while (true) {
    if (wakeup_.signalled()) return ReadStatus::kShutdown;
    const std::int64_t left_ms = (deadline_ns - MonotonicNowNs()) / 1'000'000;
    const io::WaitOutcome wait =
        io::WaitForFd(fd_, POLLIN, wakeup_, std::chrono::milliseconds(left_ms > 0 ? left_ms : 0));
    if (wait.result == io::WaitResult::kWoken) return ReadStatus::kShutdown;
    if (wait.result == io::WaitResult::kTimeout) return ReadStatus::kTimeout;
    if (wait.result == io::WaitResult::kError) {
      quiet_until_ns_ = MonotonicNowNs() + kErrorPauseNs;
      return Error{"poll " + options_.interface_name + ": " + std::strerror(wait.error)};
    }
    if (wait.result == io::WaitResult::kHangup) {
      // POLLERR: read (and so clear) the socket's pending error, or poll reports it forever.
      int error = 0;
      socklen_t length = sizeof error;
      if (::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &error, &length) != 0) error = errno;
      ++link_stats_.link_errors;
      if (error == ENODEV || error == ENXIO || error == EBADF) {
        return Disconnect(std::string("vanished (") + std::strerror(error) + ")");
      }
      quiet_until_ns_ = MonotonicNowNs() + kErrorPauseNs;
      return Error{"CAN interface " + options_.interface_name + ": " +
                   (error == ENETDOWN ? std::string("link down") : std::strerror(error))};
    }

    can_frame raw{};
    iovec iov{&raw, sizeof raw};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr message{};
    message.msg_iov = &iov;
    message.msg_iovlen = 1;
    message.msg_control = control;
    message.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &message, 0);
    const std::int64_t mono_ns = MonotonicNowNs();  // right after the read
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) continue;
      ++link_stats_.link_errors;
      if (errno == ENODEV || errno == ENXIO) {
        return Disconnect(std::string("vanished (") + Errno() + ")");
      }
      quiet_until_ns_ = MonotonicNowNs() + kErrorPauseNs;
      if (errno == ENETDOWN) return Error{"CAN interface " + options_.interface_name + " is down"};
      return Error{"recvmsg " + options_.interface_name + ": " + Errno()};
    }
    if (static_cast<std::size_t>(n) < sizeof raw) continue;  // not a classic frame
    if ((raw.can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG)) != 0) continue;

    std::int64_t stamp_ns = mono_ns;
    for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SCM_TIMESTAMPNS && options_.kernel_timestamps) {
        timespec kernel{};
        std::memcpy(&kernel, CMSG_DATA(c), sizeof kernel);
        const std::int64_t kernel_real_ns =
            static_cast<std::int64_t>(kernel.tv_sec) * 1'000'000'000 + kernel.tv_nsec;
        const std::int64_t age_ns = RealtimeNowNs() - kernel_real_ns;
        if (age_ns >= 0 && age_ns < kMaxKernelStampAgeNs) stamp_ns = MonotonicNowNs() - age_ns;
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        stats_.kernel_drops += static_cast<std::uint32_t>(drops - last_drop_count_);
        last_drop_count_ = drops;
      }
    }
    frame.stamp_ns = stamp_ns;
    frame.extended_id = (raw.can_id & CAN_EFF_FLAG) != 0;
    frame.id = raw.can_id & (frame.extended_id ? CAN_EFF_MASK : CAN_SFF_MASK);
    frame.dlc = raw.can_dlc > 8 ? std::uint8_t{8} : raw.can_dlc;
    std::memcpy(frame.data.data(), raw.data, 8);
    ++stats_.frames;
    return ReadStatus::kFrame;
  }
}

Status SocketCanFrameSource::Send(const CanFrame& frame) {
  if (fd_ < 0) return Error{"cannot send on " + options_.interface_name + ": not connected"};
  can_frame raw{};
  raw.can_id = frame.id | (frame.extended_id ? CAN_EFF_FLAG : 0U);
  raw.can_dlc = frame.dlc > 8 ? std::uint8_t{8} : frame.dlc;
  std::memcpy(raw.data, frame.data.data(), 8);
  const ssize_t n = ::write(fd_, &raw, sizeof raw);
  if (n != static_cast<ssize_t>(sizeof raw)) {
    return Error{"cannot send on " + options_.interface_name + ": " + Errno()};
  }
  return Status::Ok();
}

}  // namespace doa::can_odom
