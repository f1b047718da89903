// Real-time set-up, done once per thread at start (cactus-rt style): scheduling class and
// priority, CPU pin, and the process-wide memory lock. Each returns an error naming what failed
// so the caller can warn or refuse to start ([realtime] on_failure).
#pragma once

#include <string_view>

#include "common/result.h"
#include "daemon/config.h"

namespace doa::daemon {

// For the calling thread: names it (top/ps show it), then SCHED_FIFO/SCHED_OTHER and the pin.
Status ApplyThreadSettings(std::string_view thread_name, const ThreadSettings& settings);

// mlockall(MCL_CURRENT | MCL_FUTURE): page faults on the lidar path would cost milliseconds at
// 460 kbit/s, and the link has no flow control. Needs LimitMEMLOCK (the unit sets it).
Status LockMemory();

}  // namespace doa::daemon
