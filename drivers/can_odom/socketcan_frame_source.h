// A CanFrameSource on a SocketCAN interface (can0 on the robot, vcan0 in the emulated board):
// a CAN_RAW socket with kernel filters for the protocol's ids, kernel receive timestamps
// converted to CLOCK_MONOTONIC, and the kernel's drop counter. Where the kernel has no AF_CAN
// (containers, this development machine) Open() returns an error saying so.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "drivers/can_odom/can_frame_source.h"
#include "drivers/m10p/wakeup_event.h"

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
};

class SocketCanFrameSource final : public CanFrameSource {
 public:
  static Result<std::unique_ptr<SocketCanFrameSource>> Open(const SocketCanOptions& options);
  ~SocketCanFrameSource() override;

  Result<ReadStatus> Next(CanFrame& frame, std::chrono::milliseconds timeout) override;
  void RequestShutdown() override { wakeup_.Signal(); }
  FrameSourceStats stats() const override { return stats_; }
  std::string Describe() const override { return "socketcan " + options_.interface_name; }

  // Sends one frame on the interface (tests; the daemon never sends by default).
  Status Send(const CanFrame& frame);

 private:
  SocketCanFrameSource(int fd, const SocketCanOptions& options);

  int fd_;
  SocketCanOptions options_;
  FrameSourceStats stats_;
  std::uint32_t last_drop_count_ = 0;
  io::WakeupEvent wakeup_;
};

}  // namespace doa::can_odom
