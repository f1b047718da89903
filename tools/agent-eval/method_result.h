// One method's result on one scenario and simulator seed (doa-agent-eval's table row).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace doa::agent_eval {

struct MethodResult {
  std::string scenario;
  std::uint64_t seed = 0;
  std::string method;
  double ate_rmse_m = 0.0;
  double max_x_m = 0.0;
  double max_y_m = 0.0;
  double detection_ratio = 0.0;  // over the updates with a matched label
  double mean_a = 0.0;
  double degenerate_fraction = 0.0;  // of the updates
  std::uint64_t updates = 0;
  double fused_per_update = 0.0;  // particles that kept p_c, mean per update
  double ms_per_update = 0.0;
};

// Methods that output a degeneracy decision of their own (detection is reported for them):
// not the baselines (odometry, along-track), not off (a ≡ 0) and not the oracle (the labels).
inline bool DecidesDegeneracy(const std::string& method) {
  return method != "off" && method != "oracle" && method != "odometry" && method != "along-track";
}

// The result of `method` on (scenario, seed), or nullptr.
inline const MethodResult* FindResult(const std::vector<MethodResult>& results,
                                      const std::string& scenario, std::uint64_t seed,
                                      const std::string& method) {
  for (const MethodResult& r : results) {
    if (r.scenario == scenario && r.seed == seed && r.method == method) return &r;
  }
  return nullptr;
}

}  // namespace doa::agent_eval
