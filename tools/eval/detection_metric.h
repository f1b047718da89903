// Degeneracy detection success ratio (the paper's Table III): a factor series (doa-offline's
// factor.csv, one row per filter update) against the simulator's ground-truth labels
// (labels.csv, one row per revolution). A row counts as "detected degenerate" when a >
// threshold (0.75 for the DOA agent, the paper's choice); it is a success when that agrees with
// the label of the revolution nearest in time (within max_dt_s, else the row is unmatched).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/result.h"

namespace doa::eval {

struct FactorRow {
  std::int64_t stamp_ns = 0;
  double factor = 0.0;
};

struct LabelPoint {
  std::int64_t stamp_ns = 0;
  bool degenerate = false;
};

struct DetectionOptions {
  double threshold = 0.75;
  double max_dt_s = 0.05;
};

struct DetectionResult {
  std::size_t matched = 0;
  std::size_t unmatched = 0;
  std::size_t true_positive = 0;   // a > threshold, label degenerate
  std::size_t true_negative = 0;   // a ≤ threshold, label not degenerate
  std::size_t false_positive = 0;  // a > threshold, label not degenerate
  std::size_t false_negative = 0;  // a ≤ threshold, label degenerate
  double success_ratio() const {
    return matched == 0
               ? 0.0
               : static_cast<double>(true_positive + true_negative) / static_cast<double>(matched);
  }
};

// factor.csv: header `t,a[,source]`, then `t_seconds,a[,name]` rows. Errors name file and line.
Result<std::vector<FactorRow>> ParseFactorCsv(const std::string& text, const std::string& source);
Result<std::vector<FactorRow>> ReadFactorCsv(const std::string& path);

// `labels` sorted by stamp.
DetectionResult EvaluateDetection(const std::vector<FactorRow>& factors,
                                  const std::vector<LabelPoint>& labels,
                                  const DetectionOptions& options = {});

}  // namespace doa::eval
