// Size and shape of one update's particle clouds (p_u after the motion model, p_z after scan
// matching): what the network's input normalisation has to cope with (nn/engine/normalize.h).
// doa-offline --cloud-stats writes one row per update (tools/offline), so the clouds of a real
// log can be compared with the simulator's. Not on the hot path.
#pragma once

#include "slam/update_record.h"

namespace doa::slam {

struct CloudStatistics {
  double motion_rms_spread_m = 0.0;   // RMS distance of the p_u from their centroid (s_u)
  double matched_rms_spread_m = 0.0;  // the same for the p_z
  double mean_correction_m = 0.0;     // mean over particles of |p_z − p_u| (x, y)
  // Minor/major axis ratio (sqrt of the eigenvalue ratio of the 2×2 covariance) of the p_u
  // cloud: 0 for particles on a line (a corridor's free direction), 1 for a round cloud.
  double motion_axis_ratio = 0.0;
  double correction_axis_ratio = 0.0;  // the same for the corrections p_z − p_u
};

// An empty record gives all zeros; a cloud with no spread has axis ratio 0.
CloudStatistics ComputeCloudStatistics(const UpdateRecord& update);

}  // namespace doa::slam
