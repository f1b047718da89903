// A CanFrameSource on a SocketCAN interface (can0 on the robot, vcan0 in the emulated board):
// a CAN_RAW socket with kernel filters for the protocol's ids, kernel receive timestamps
// converted to CLOCK_MONOTONIC, and the kernel's drop counter. Where the kernel has no AF_CAN
// (containers, this development machine) Open() returns an error saying so.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/wakeup_event.h"
#include "drivers/can_odom/can_frame_source.h"

namespace doa::can_odom {

struct SocketCanOptions {
  std::string interface_name = "can0";
  // Standard (11-bit) ids to receive; empty receives every frame. Filtering happens in the
  // kernel, so unused traffic never wakes the odometry thread.
  std::vector<std::uint32_t> standard_ids;
  // Use the kernel's receive timestamp (SO_TIMESTAMPNS, CLOCK_REALTIME, converted to
  // CLOCK_MONOTONIC by the offset between the clocks measured at read time). When it is
  // missing or implausible (> 5 s old or in the future: a wall-clock step), or when false,
  // the stamp is CLOCK_MONOTONIC taken right after recvmsg().
  bool kernel_timestamps = true;
  // A missing interface (a USB-CAN adapter not plugged in yet) is not an error at Open(): the
  // source starts disconnected and keeps trying, as after the adapter is unplugged.
  bool wait_for_interface = false;
  std::chrono::milliseconds reopen_initial_backoff{100};
  std::chrono::milliseconds reopen_max_backoff{2000};
};

struct SocketCanStats {
  std::uint64_t link_errors = 0;  // socket errors read (interface down, bus errors, vanished)
  std::uint64_t reopens = 0;      // successful reopens after the interface vanished
};

// Link faults: `ip link set can0 down` leaves an error on the socket (ENETDOWN) that poll()
// reports as POLLERR until it is read; Next() reads it (SO_ERROR), reports it once as an error
// and waits at least error_pause before polling again, so the odometry thread never spins. A
// vanished interface (ENODEV: the adapter unplugged) closes the socket; Next() then reopens it
// by name with exponential back-off (the replugged adapter gets a new ifindex), answering
// kTimeout meanwhile.
class SocketCanFrameSource final : public CanFrameSource {
 public:
  static Result<std::unique_ptr<SocketCanFrameSource>> Open(const SocketCanOptions& options);
  ~SocketCanFrameSource() override;

  Result<ReadStatus> Next(CanFrame& frame, std::chrono::milliseconds timeout) override;
  void RequestShutdown() override { wakeup_.Signal(); }
  FrameSourceStats stats() const override { return stats_; }
  std::string Describe() const override {
    return "socketcan " + options_.interface_name + (fd_ < 0 ? " (not connected: retrying)" : "");
  }

  // Sends one frame on the interface (tests; the daemon never sends by default).
  Status Send(const CanFrame& frame);

  bool connected() const { return fd_ >= 0; }
  const SocketCanStats& link_stats() const { return link_stats_; }

 private:
  explicit SocketCanFrameSource(const SocketCanOptions& options);
  // A CAN_RAW socket bound to the interface (by name, now), with filters and stamps set up.
  Status Connect();
  Error Disconnect(const std::string& why);
  // Sleeps until `until_ns` or a shutdown request; false on shutdown.
  bool PauseUntil(std::int64_t until_ns, std::int64_t deadline_ns);

  int fd_ = -1;
  SocketCanOptions options_;
  FrameSourceStats stats_;
  SocketCanStats link_stats_;
  std::uint32_t last_drop_count_ = 0;
  std::int64_t next_reopen_ns_ = 0;
  std::int64_t quiet_until_ns_ = 0;  // after a link error: no poll before this
  std::chrono::milliseconds backoff_;
  io::WakeupEvent wakeup_;
};

}  // namespace doa::can_odom
