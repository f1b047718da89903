// doa-board-can-player: replays a candump log onto a SocketCAN interface inside the emulated
// board at the log's timestamps. The host starts it, so that the CAN frames and the lidar bytes
// the host feeds through the USB-serial adapter share one time origin.
//
// Console protocol (stdout to the host, stdin from it):
//   player -> host  DOA-BOARD ready can-player frames=N first_ns=F last_ns=L
//   host -> player  go ORIGIN_NS        (the log time that maps to the moment the line is read)
//   player -> host  DOA-BOARD can-player-start t0_mono_ns=T origin_ns=O
//   frame k is written at CLOCK_MONOTONIC T + (stamp_k - O), absolute-deadline sleeps
//   player -> host  DOA-BOARD can-player result=pass frames=N sent=N ... (lateness statistics)
// The player stands in for the CAN controller, which on the robot delivers frames whatever the
// CPU is doing: it runs SCHED_FIFO above the daemon's threads (config [realtime]: 80 at most),
// pinned to a CPU the daemon does not pin to, with its memory locked, so a long filter update
// on the emulated CPU does not delay the frames (which the daemon stamps on receipt).
// `doa-board-can-player --help` lists the options.
#include <linux/can.h>
#include <net/if.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "common/command_line.h"
#include "common/monotonic_clock.h"
#include "drivers/can_odom/candump_log.h"

namespace {

using doa::can_odom::CanFrame;

int OpenCanSocket(const std::string& iface) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return -1;
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, IFNAMSIZ, "%s", iface.c_str());
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    close(fd);
    return -1;
  }
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) {
    close(fd);
    return -1;
  }
  return fd;
}

void SleepUntilNs(std::int64_t due_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(due_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(due_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

can_frame ToKernelFrame(const CanFrame& frame) {
  can_frame out{};
  out.can_id = frame.id | (frame.extended_id ? CAN_EFF_FLAG : 0U);
  out.len = frame.dlc;
  std::copy_n(frame.data.begin(), frame.dlc, out.data);
  return out;
}

// SCHED_FIFO at `priority`, pinned to `cpu` (-1: not pinned), memory locked. Returns what
// failed (empty when everything took effect); the replay still runs, with the reason printed.
std::string BecomeRealtime(int priority, int cpu) {
  std::string failed;
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(cpu), &set);
    if (sched_setaffinity(0, sizeof(set), &set) != 0)
      failed += "affinity:" + std::string(std::strerror(errno)) + ";";
  }
  if (priority > 0) {
    sched_param param{};
    param.sched_priority = priority;
    if (sched_setscheduler(0, SCHED_FIFO, &param) != 0)
      failed += "fifo:" + std::string(std::strerror(errno)) + ";";
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    failed += "mlockall:" + std::string(std::strerror(errno)) + ";";
  return failed;
}

double PercentileUs(std::vector<std::int64_t> values_ns, double fraction) {
  if (values_ns.empty()) return 0.0;
  const auto index = static_cast<std::size_t>(fraction * static_cast<double>(values_ns.size() - 1));
  std::nth_element(values_ns.begin(), values_ns.begin() + static_cast<std::ptrdiff_t>(index),
                   values_ns.end());
  return static_cast<double>(values_ns[index]) * 1e-3;
}

}  // namespace

int main(int argc, char** argv) {
  std::string log_path;
  std::string iface = "vcan0";
  int rt_priority = 90;
  int cpu = 2;
  CLI::App app{
      "Replays a candump log onto a CAN interface at its stamps (the drivers' candump "
      "reader).",
      "doa-board-can-player"};
  app.add_option("--log", log_path, "the candump log (odom.candump)")->required();
  app.add_option("--iface", iface, "the CAN interface")->capture_default_str();
  app.add_option("--rt-priority", rt_priority, "SCHED_FIFO priority of the player")
      ->capture_default_str();
  app.add_option("--cpu", cpu, "the CPU the player is pinned to")->capture_default_str();
  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;
  const auto log = doa::can_odom::ReadCandumpFile(log_path);
  if (!log.ok()) {
    std::printf("DOA-BOARD can-player result=fail error=\"%s\"\n", log.error().message.c_str());
    return 1;
  }
  const std::vector<CanFrame>& frames = log->frames;
  if (frames.empty()) {
    std::printf("DOA-BOARD can-player result=fail error=\"%s: no frames\"\n", log_path.c_str());
    return 1;
  }
  const int fd = OpenCanSocket(iface);
  if (fd < 0) {
    std::printf("DOA-BOARD can-player result=fail error=\"%s: %s\"\n", iface.c_str(),
                std::strerror(errno));
    return 1;
  }

  const std::string rt_failed = BecomeRealtime(rt_priority, cpu);
  std::printf(
      "DOA-BOARD ready can-player frames=%zu first_ns=%lld last_ns=%lld rt_priority=%d "
      "cpu=%d rt_failed=\"%s\"\n",
      frames.size(), static_cast<long long>(frames.front().stamp_ns),
      static_cast<long long>(frames.back().stamp_ns), rt_priority, cpu, rt_failed.c_str());
  std::fflush(stdout);
  std::string word;
  long long origin_ns = 0;
  if (!(std::cin >> word >> origin_ns) || word != "go") {
    std::printf("DOA-BOARD can-player result=fail error=\"expected 'go ORIGIN_NS' on stdin\"\n");
    return 1;
  }
  const std::int64_t t0_ns = doa::MonotonicNowNs();
  std::printf("DOA-BOARD can-player-start t0_mono_ns=%lld origin_ns=%lld\n",
              static_cast<long long>(t0_ns), origin_ns);
  std::fflush(stdout);

  std::vector<std::int64_t> late_ns;
  late_ns.reserve(frames.size());
  std::uint64_t sent = 0;
  std::uint64_t write_errors = 0;
  std::uint64_t retries = 0;
  for (const CanFrame& frame : frames) {
    const std::int64_t due_ns = t0_ns + (frame.stamp_ns - origin_ns);
    SleepUntilNs(due_ns);
    const can_frame out = ToKernelFrame(frame);
    // ENOBUFS: the interface's queue is momentarily full; vcan drains it at once, so retry.
    ssize_t written = -1;
    for (int attempt = 0; attempt < 100; ++attempt) {
      written = write(fd, &out, sizeof(out));
      if (written >= 0 || errno != ENOBUFS) break;
      ++retries;
      usleep(100);
    }
    if (written != static_cast<ssize_t>(sizeof(out))) {
      ++write_errors;
      continue;
    }
    late_ns.push_back(std::max<std::int64_t>(0, doa::MonotonicNowNs() - due_ns));
    ++sent;
  }
  close(fd);
  const bool pass = sent == frames.size() && write_errors == 0;
  std::printf(
      "DOA-BOARD can-player result=%s iface=%s frames=%zu sent=%llu write_errors=%llu "
      "enobufs_retries=%llu late_p50_us=%.0f late_p99_us=%.0f late_max_us=%.0f duration_s=%.3f\n",
      pass ? "pass" : "fail", iface.c_str(), frames.size(), static_cast<unsigned long long>(sent),
      static_cast<unsigned long long>(write_errors), static_cast<unsigned long long>(retries),
      PercentileUs(late_ns, 0.5), PercentileUs(late_ns, 0.99), PercentileUs(late_ns, 1.0),
      doa::NsToSeconds(doa::MonotonicNowNs() - t0_ns));
  return pass ? 0 : 1;
}
