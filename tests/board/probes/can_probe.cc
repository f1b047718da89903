// doa-board-can-probe: proves SocketCAN on the emulated board before the real drivers run there.
// One CAN_RAW socket sends frames on the interface; a second socket, with a kernel filter for
// 0x311 only and SO_TIMESTAMPNS, receives them. Checks: every 0x311 arrives once, in order, with
// its payload; no 0x221 passes the filter; kernel receive stamps never decrease and lie between
// the send and the read. Prints one "DOA-BOARD can-probe ..." line; exit 0 pass, 1 fail,
// 2 when the kernel has no AF_CAN (this development machine) or on a usage error.
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "common/command_line.h"

namespace {

std::int64_t RealtimeNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Opens a CAN_RAW socket bound to `iface`; -1 with errno set on failure.
int OpenBound(const std::string& iface) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return -1;
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, IFNAMSIZ, "%s", iface.c_str());
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int saved = errno;
    close(fd);
    errno = saved;
    return -1;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) {
    const int saved = errno;
    close(fd);
    errno = saved;
    return -1;
  }
  return fd;
}

// Frame k of the test pattern: even k are 0x311 (what the receiver wants), odd k are 0x221.
can_frame PatternFrame(std::uint32_t k) {
  can_frame frame{};
  frame.can_id = (k % 2 == 0) ? 0x311U : 0x221U;
  frame.len = 8;
  for (std::uint32_t b = 0; b < 8; ++b)
    frame.data[b] = static_cast<std::uint8_t>((k * 7U + b) & 0xFFU);
  return frame;
}

struct Received {
  can_frame frame{};
  std::int64_t kernel_stamp_ns = 0;
};

// Reads one frame with its SCM_TIMESTAMPNS stamp; false on timeout or error.
bool ReceiveOne(int fd, int timeout_ms, Received& out) {
  pollfd pfd{fd, POLLIN, 0};
  if (poll(&pfd, 1, timeout_ms) <= 0) return false;
  iovec iov{&out.frame, sizeof(out.frame)};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof(control);
  if (recvmsg(fd, &msg, 0) != static_cast<ssize_t>(sizeof(can_frame))) return false;
  out.kernel_stamp_ns = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
      out.kernel_stamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string iface = "vcan0";
  std::uint32_t frames = 1000;
  CLI::App app{
      "Proves the guest's SocketCAN plumbing: two CAN_RAW sockets, the kernel filter "
      "(0x311 only) and SO_TIMESTAMPNS stamps (exit 2 without AF_CAN).",
      "doa-board-can-probe"};
  app.add_option("--iface", iface, "the CAN interface")->capture_default_str();
  app.add_option("--frames", frames, "frames sent")->capture_default_str();
  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;

  const int tx = OpenBound(iface);
  if (tx < 0) {
    const bool no_af_can = errno == EAFNOSUPPORT;
    std::printf("DOA-BOARD can-probe result=%s iface=%s error=\"%s\"\n",
                no_af_can ? "skip" : "fail", iface.c_str(), std::strerror(errno));
    return no_af_can ? 2 : 1;
  }
  const int rx = OpenBound(iface);
  const can_filter filter{0x311U, CAN_SFF_MASK};
  const int on = 1;
  if (rx < 0 || setsockopt(rx, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof(filter)) < 0 ||
      setsockopt(rx, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on)) < 0) {
    std::printf("DOA-BOARD can-probe result=fail iface=%s error=\"rx socket: %s\"\n", iface.c_str(),
                std::strerror(errno));
    return 1;
  }

  std::uint32_t received = 0;
  std::uint32_t wrong = 0;
  std::int64_t last_stamp_ns = 0;
  std::uint32_t stamp_errors = 0;
  std::int64_t max_latency_ns = 0;
  const std::int64_t start_ns = RealtimeNowNs();
  for (std::uint32_t k = 0; k < frames; ++k) {
    const can_frame frame = PatternFrame(k);
    const std::int64_t sent_ns = RealtimeNowNs();
    if (write(tx, &frame, sizeof(frame)) != static_cast<ssize_t>(sizeof(frame))) {
      std::printf("DOA-BOARD can-probe result=fail iface=%s error=\"write frame %u: %s\"\n",
                  iface.c_str(), k, std::strerror(errno));
      return 1;
    }
    if (frame.can_id != 0x311U) continue;
    Received got;
    if (!ReceiveOne(rx, 1000, got)) {
      ++wrong;
      continue;
    }
    const std::int64_t read_ns = RealtimeNowNs();
    if (got.frame.can_id != frame.can_id || std::memcmp(got.frame.data, frame.data, 8) != 0)
      ++wrong;
    if (got.kernel_stamp_ns < last_stamp_ns || got.kernel_stamp_ns < sent_ns ||
        got.kernel_stamp_ns > read_ns) {
      ++stamp_errors;
    }
    if (got.kernel_stamp_ns - sent_ns > max_latency_ns)
      max_latency_ns = got.kernel_stamp_ns - sent_ns;
    last_stamp_ns = got.kernel_stamp_ns;
    ++received;
  }
  // Anything still queued would be a frame the filter should have rejected.
  Received extra;
  std::uint32_t leaked = 0;
  while (ReceiveOne(rx, 50, extra)) ++leaked;
  const double elapsed_s = static_cast<double>(RealtimeNowNs() - start_ns) * 1e-9;
  const std::uint32_t expected = (frames + 1) / 2;
  const bool pass = received == expected && wrong == 0 && stamp_errors == 0 && leaked == 0;
  std::printf(
      "DOA-BOARD can-probe result=%s iface=%s sent=%u received_0x311=%u expected=%u wrong=%u "
      "filtered_leaks=%u stamp_errors=%u max_stamp_latency_us=%.1f elapsed_s=%.3f\n",
      pass ? "pass" : "fail", iface.c_str(), frames, received, expected, wrong, leaked,
      stamp_errors, static_cast<double>(max_latency_ns) * 1e-3, elapsed_s);
  close(tx);
  close(rx);
  return pass ? 0 : 1;
}
