// A replay folder's meta.txt (docs/replay-format.md) as the daemon reads it: the simulated
// robot's sensor set-up (M10P rotation sense, angle offset, range window, lidar mounting, track
// width) and, optionally, the update thresholds the scenario is evaluated with. Validated like
// the configuration file (same ranges, through the same reader): a value out of range, NaN or
// infinite, a key the format does not define, a line that is not key=value or a key given twice
// is an error `meta.txt:LINE: ...`. The format's other keys (scenario, seed, counts, ...) are
// checked to be numbers where they are numbers, and otherwise left alone.
#pragma once

#include <string>
#include <string_view>

#include "common/result.h"
#include "daemon/config.h"

namespace doa::daemon {

Status ApplyReplayMetaText(std::string_view text, const std::string& source_name,
                           bool update_thresholds, DaemonConfig& config);

}  // namespace doa::daemon
