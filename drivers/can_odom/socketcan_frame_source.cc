#include "drivers/can_odom/socketcan_frame_source.h"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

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

SocketCanFrameSource::SocketCanFrameSource(int fd, const SocketCanOptions& options)
    : fd_(fd), options_(options) {}

SocketCanFrameSource::~SocketCanFrameSource() {
  if (fd_ >= 0) ::close(fd_);
}

Result<std::unique_ptr<SocketCanFrameSource>> SocketCanFrameSource::Open(
    const SocketCanOptions& options) {
  const std::string& name = options.interface_name;
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    return Error{
        "SocketCAN is not available: socket(AF_CAN, SOCK_RAW, CAN_RAW) failed: " + Errno() +
        " (this kernel has no CAN support: load the can and can_raw modules, or replay "
        "a candump log instead)"};
  }
  auto fail = [fd](std::string message) -> Result<std::unique_ptr<SocketCanFrameSource>> {
    ::close(fd);
    return Error{std::move(message)};
  };
  if (name.empty() || name.size() >= IFNAMSIZ) return fail("bad CAN interface name `" + name + "`");
  const unsigned index = ::if_nametoindex(name.c_str());
  if (index == 0) return fail("no CAN interface " + name + ": " + Errno());

  // Kernel filters: exactly these standard data frames (no extended, no RTR).
  std::vector<can_filter> filters;
  for (std::uint32_t id : options.standard_ids) {
    if (id > kMaxStandardId) return fail("CAN filter id " + std::to_string(id) + " is not 11-bit");
    filters.push_back({id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
  }
  if (!filters.empty() &&
      ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0) {
    return fail("cannot set CAN filters on " + name + ": " + Errno());
  }
  const int on = 1;
  if (options.kernel_timestamps &&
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
  std::unique_ptr<SocketCanFrameSource> source(new SocketCanFrameSource(fd, options));
  if (!source->wakeup_.ok()) return Error{"eventfd: " + Errno()};
  return source;
}

Result<ReadStatus> SocketCanFrameSource::Next(CanFrame& frame, std::chrono::milliseconds timeout) {
  const std::int64_t deadline_ns = MonotonicNowNs() + timeout.count() * 1'000'000;
  while (true) {
    if (wakeup_.signalled()) return ReadStatus::kShutdown;
    const std::int64_t left_ms = (deadline_ns - MonotonicNowNs()) / 1'000'000;
    const io::WaitOutcome wait =
        io::WaitForFd(fd_, POLLIN, wakeup_, std::chrono::milliseconds(left_ms > 0 ? left_ms : 0));
    if (wait.result == io::WaitResult::kWoken) return ReadStatus::kShutdown;
    if (wait.result == io::WaitResult::kTimeout) return ReadStatus::kTimeout;
    if (wait.result == io::WaitResult::kError) {
      return Error{"poll " + options_.interface_name + ": " + std::strerror(wait.error)};
    }
    if (wait.result == io::WaitResult::kHangup) {
      return Error{"CAN interface " + options_.interface_name + " went down"};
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
