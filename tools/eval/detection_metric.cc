#include "tools/eval/detection_metric.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "sim/labels_csv.h"

namespace doa::eval {

Result<std::vector<FactorRow>> ParseFactorCsv(const std::string& text, const std::string& source) {
  std::vector<FactorRow> rows;
  std::istringstream stream(text);
  std::string line;
  int line_number = 0;
  while (std::getline(stream, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (line_number == 1 && line.rfind("t,", 0) == 0) continue;  // header
    auto fail = [&](const std::string& what) {
      return Error{source + ":" + std::to_string(line_number) + ": " + what};
    };
    const std::size_t c1 = line.find(',');
    if (c1 == std::string::npos) return fail("expected `t,a[,source]`");
    std::size_t c2 = line.find(',', c1 + 1);
    if (c2 == std::string::npos) c2 = line.size();
    auto stamp = sim::ParseSecondsToNs(line.substr(0, c1));
    if (!stamp) return fail(stamp.error().message);
    const std::string a_text = line.substr(c1 + 1, c2 - c1 - 1);
    double a = 0.0;
    const auto [ptr, ec] = std::from_chars(a_text.data(), a_text.data() + a_text.size(), a);
    if (ec != std::errc() || ptr != a_text.data() + a_text.size() || !std::isfinite(a)) {
      return fail("a is not a number: '" + a_text + "'");
    }
    rows.push_back({*stamp, a});
  }
  return rows;
}

Result<std::vector<FactorRow>> ReadFactorCsv(const std::string& path) {
  std::ifstream file(path);
  if (!file) return Error{"cannot open factor file " + path};
  std::stringstream buffer;
  buffer << file.rdbuf();
  return ParseFactorCsv(buffer.str(), path);
}

DetectionResult EvaluateDetection(const std::vector<FactorRow>& factors,
                                  const std::vector<LabelPoint>& labels,
                                  const DetectionOptions& options) {
  DetectionResult r;
  const auto max_dt_ns = static_cast<std::int64_t>(std::llround(options.max_dt_s * 1e9));
  for (const FactorRow& f : factors) {
    const auto after =
        std::lower_bound(labels.begin(), labels.end(), f.stamp_ns,
                         [](const LabelPoint& l, std::int64_t t) { return l.stamp_ns < t; });
    const LabelPoint* nearest = nullptr;
    if (after != labels.end()) nearest = &*after;
    if (after != labels.begin()) {
      const LabelPoint* before = &*std::prev(after);
      if (nearest == nullptr || f.stamp_ns - before->stamp_ns < nearest->stamp_ns - f.stamp_ns) {
        nearest = before;
      }
    }
    if (nearest == nullptr || std::llabs(nearest->stamp_ns - f.stamp_ns) > max_dt_ns) {
      ++r.unmatched;
      continue;
    }
    ++r.matched;
    const bool detected = f.factor > options.threshold;
    if (detected && nearest->degenerate) ++r.true_positive;
    if (!detected && !nearest->degenerate) ++r.true_negative;
    if (detected && !nearest->degenerate) ++r.false_positive;
    if (!detected && nearest->degenerate) ++r.false_negative;
  }
  return r;
}

}  // namespace doa::eval
