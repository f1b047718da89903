// labels.csv of a replay folder (docs/replay-format.md): `stamp_s,degenerate,eigen_ratio`, one row
// per lidar revolution, stamp = the scan's first_stamp_ns. Read exactly (nanoseconds from the
// decimal text), for the detection metric and the oracle.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/result.h"

namespace doa::sim {

struct LabelRow {
  std::int64_t stamp_ns = 0;
  bool degenerate = false;
  double eigen_ratio = 0.0;
};

// Decimal seconds ("1700000000.100531230") → nanoseconds, exactly (at most 9 decimals used).
Result<std::int64_t> ParseSecondsToNs(const std::string& text);
std::string FormatLabelsCsvRow(const LabelRow& row);
// A malformed line is an error `path:line: ...`; rows must be in stamp order.
Result<std::vector<LabelRow>> ParseLabelsCsv(const std::string& text, const std::string& source);
Result<std::vector<LabelRow>> ReadLabelsCsv(const std::string& path);

}  // namespace doa::sim
