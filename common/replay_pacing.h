// Real-time pacing of recorded streams (the M10P replay and the candump frame source): a
// recorded stamp is due at start + (stamp − origin)/speed on CLOCK_MONOTONIC. Give both
// sources of one replay folder the same start and origin so lidar and CAN stay in step.
#pragma once

#include <cstdint>
#include <limits>

namespace doa::io {

enum class Pacing : std::uint8_t {
  kRealTime,         // deliver each record when it is due
  kAsFastAsPossible  // deliver immediately
};

enum class StampMode : std::uint8_t {
  kRecorded,  // deliver the recorded stamps (the replay's own clock; the default)
  kReceive    // stamp with CLOCK_MONOTONIC at delivery, as a live source would
};

struct ReplayClock {
  Pacing pacing = Pacing::kAsFastAsPossible;
  StampMode stamps = StampMode::kRecorded;
  double speed = 1.0;  // > 0; 2 plays twice as fast
  // CLOCK_MONOTONIC time at which `origin_stamp_ns` is due; 0 = when the first record is read.
  std::int64_t start_mono_ns = 0;
  // Recorded stamp that maps to the start; kUseFirstStamp = the source's first record.
  static constexpr std::int64_t kUseFirstStamp = std::numeric_limits<std::int64_t>::min();
  std::int64_t origin_stamp_ns = kUseFirstStamp;

  // When the record stamped `stamp_ns` is due (CLOCK_MONOTONIC ns), given resolved start/origin.
  std::int64_t DueMonoNs(std::int64_t stamp_ns) const {
    const double offset_ns = static_cast<double>(stamp_ns - origin_stamp_ns) / speed;
    return start_mono_ns + static_cast<std::int64_t>(offset_ns);
  }
};

}  // namespace doa::io
