// A CanFrameSource that plays a candump log (a replay folder's odom.candump), in real time or
// as fast as possible, with the recorded stamps or receive stamps (io::ReplayClock).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "common/replay_pacing.h"
#include "common/wakeup_event.h"
#include "drivers/can_odom/can_frame_source.h"
#include "drivers/can_odom/candump_log.h"

namespace doa::can_odom {

class CandumpFrameSource final : public CanFrameSource {
 public:
  static Result<std::unique_ptr<CandumpFrameSource>> Open(const std::string& path,
                                                          const io::ReplayClock& clock = {},
                                                          const CandumpReadOptions& options = {});
  Result<ReadStatus> Next(CanFrame& frame, std::chrono::milliseconds timeout) override;
  void RequestShutdown() override { wakeup_.Signal(); }
  FrameSourceStats stats() const override;
  std::string Describe() const override { return "candump " + reader_.path(); }

 private:
  CandumpFrameSource(CandumpFileReader reader, const io::ReplayClock& clock);

  CandumpFileReader reader_;
  io::ReplayClock clock_;
  bool clock_started_ = false;
  std::optional<CanFrame> pending_;  // read ahead, waiting to be due
  bool end_of_stream_ = false;
  std::uint64_t frames_ = 0;
  io::WakeupEvent wakeup_;
};

}  // namespace doa::can_odom
