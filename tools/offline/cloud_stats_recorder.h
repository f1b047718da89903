// doa-offline --cloud-stats: wraps the --doa source, records the size and shape of the clouds of
// every update it is asked about (slam/cloud_statistics.h), then lets it decide. The rows become
// clouds.csv; the decision and the filter are unchanged.
#pragma once

#include <fmt/format.h>

#include <string>
#include <string_view>

#include "slam/cloud_statistics.h"
#include "slam/degeneracy_source.h"

namespace doa::offline {

class CloudStatsRecorder final : public slam::DegeneracySource {
 public:
  explicit CloudStatsRecorder(slam::DegeneracySource& inner) : inner_(inner) {}

  double FactorFor(const slam::UpdateRecord& update) override {
    const slam::CloudStatistics s = slam::ComputeCloudStatistics(update);
    csv_ += fmt::format("{:.6f},{:.6f},{:.6f},{:.6f},{:.4f},{:.4f}\n",
                        static_cast<double>(update.stamp_ns) * 1e-9, s.motion_rms_spread_m,
                        s.matched_rms_spread_m, s.mean_correction_m, s.motion_axis_ratio,
                        s.correction_axis_ratio);
    return inner_.FactorFor(update);
  }
  std::string_view Name() const override { return inner_.Name(); }
  void Reset() override { inner_.Reset(); }

  const std::string& csv() const { return csv_; }

 private:
  slam::DegeneracySource& inner_;
  std::string csv_ =
      "t,motion_rms_spread_m,matched_rms_spread_m,mean_correction_m,motion_axis_ratio,"
      "correction_axis_ratio\n";
};

}  // namespace doa::offline
