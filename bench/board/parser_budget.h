// Cost of the M10P receive path per lidar revolution: parser + scan assembler
// (drivers/m10p/m10p_decoder.h) over the replay's bytes, fed packet by packet with the index
// stamps as the daemon's lidar thread feeds each read. The sink only counts, so the cost is the
// driver's alone.
#pragma once

#include <cstdint>

#include "bench/board/call_stats.h"
#include "bench/board/replay_input.h"

namespace doa::board {

BudgetRow MeasureParserPerRevolution(const ReplayLidar& lidar, std::int64_t clock_overhead);

}  // namespace doa::board
