// The recorder's options from the daemon's configuration: the folder, and the replay keys of
// meta.txt (docs/replay-format.md) that make `doa-slamd --replay FILE.mcap` and `doa-offline
// --log FILE.mcap` decode and filter the recording as this run did.
#pragma once

#include "daemon/config.h"
#include "daemon/record/recorder.h"

namespace doa::daemon {

RecorderOptions RecorderOptionsFor(const DaemonConfig& config, bool lossless);

}  // namespace doa::daemon
