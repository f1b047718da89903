// doa-offline --trace-updates: one CSV row per particle per update with what the fusion saw and
// did (p_u, p_z, the kept pose, the match score, the weight after the likelihood, whether it is
// the best particle; on an update that resampled, weights and best refer to the resampled set),
// so that a corridor run can be taken apart update by update: where the
// cloud goes along the axis, which particle the weights favour, what resampling keeps.
#pragma once

#include <fmt/format.h>

#include <cstddef>
#include <string>

#include "slam/update_record.h"

namespace doa::offline {

class UpdateTrace {
 public:
  void Add(const slam::UpdateRecord& update, const slam::UpdateOutcome& outcome) {
    const double t = static_cast<double>(update.stamp_ns) * 1e-9;
    for (std::size_t i = 0; i < update.particles.size(); ++i) {
      const slam::ParticleRecord& r = update.particles[i];
      const Pose2D& kept = outcome.chosen_poses[i];
      csv_ += fmt::format(
          "{},{:.6f},{:.6f},{},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},"
          "{:.3f},{:.3f},{:.6g},{:d},{:d},{:.4f}\n",
          update.update_index, t, outcome.degeneracy_factor, i, r.motion_pose.x_m,
          r.motion_pose.y_m, r.motion_pose.yaw_rad, r.matched_pose.x_m, r.matched_pose.y_m,
          r.matched_pose.yaw_rad, kept.x_m, kept.y_m, kept.yaw_rad, r.match_score,
          outcome.fused_scores[i], outcome.weights[i], i == outcome.best_particle ? 1 : 0,
          outcome.resampled ? 1 : 0, update.scan_information.weak_ratio);
    }
  }
  const std::string& csv() const { return csv_; }

 private:
  std::string csv_ =
      "update,t,a,particle,u_x,u_y,u_yaw,z_x,z_y,z_yaw,kept_x,kept_y,kept_yaw,score_z,score_c,"
      "weight,"
      "best,resampled,weak_ratio\n";
};

}  // namespace doa::offline
