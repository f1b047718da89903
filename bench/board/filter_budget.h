// Cost of one particle-filter update (slam/particle_filter.h) with the robot's settings on the
// replay's M10P scans: AddReading (motion model, and for a triggering reading the scan matching
// of every particle) + CompleteUpdate (fusion, weights, resampling, map registration). Worker
// threads are forced to 0: the count is the whole update's work on one core. The degeneracy
// factor is fixed at 0.5 so the fusion path (the fused pose scored for every particle) is paid,
// as it is whenever the agent says "degenerate".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bench/board/call_stats.h"
#include "common/result.h"

namespace doa::board {

// Settings that replace the config's when set (>= 0 / > 0). The update thresholds: the budget
// needs many updates from a short replay, and the cost of one update does not depend on how
// often they happen. every_beam: GMapping's beams (every beam matched, weighed and traced,
// slam/beam_selection.h off), to price the config's selection against it in the same run.
struct FilterOverrides {
  double linear_update_m = -1.0;
  double angular_update_rad = -1.0;
  bool every_beam = false;
};

// Scans and odometry come from sim::ReplayFolderReader (the drivers' decoder and integrator,
// the pairs doa-offline reads). `config_path`: doa-slamd's TOML, whose [slam] tables the robot
// runs (slam/filter_config_toml.h); empty: FilterConfig defaults. Measures up to `max_updates`
// updates.
Result<std::vector<BudgetRow>> MeasureFilterUpdates(const std::string& replay_dir,
                                                    const std::string& config_path,
                                                    const FilterOverrides& overrides,
                                                    std::size_t max_updates,
                                                    std::int64_t clock_overhead);

}  // namespace doa::board
