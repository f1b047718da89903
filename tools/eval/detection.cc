// doa-eval detection --factor factor.csv --labels labels.csv [--threshold 0.75] [--max-dt S]
// The degeneracy detection success ratio (tools/eval/detection_metric.h). Last stdout line:
//   detection_ratio=X matched=N true_positive=N true_negative=N false_positive=N
//   false_negative=N threshold=X
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "sim/labels_csv.h"
#include "tools/eval/detection_metric.h"
#include "tools/eval/subcommands.h"

namespace doa::eval {
namespace {

constexpr const char* kUsage =
    "usage: doa-eval detection --factor FILE --labels FILE [options]\n"
    "  --factor FILE     factor series `t,a[,source]` (doa-offline's factor.csv)\n"
    "  --labels FILE     ground-truth labels `stamp_s,degenerate,eigen_ratio` (labels.csv)\n"
    "  --threshold X     a > X counts as detected degenerate (default 0.75, the paper's)\n"
    "  --max-dt S        largest factor-to-label time difference (default 0.05)\n";

}  // namespace

int RunDetection(int argc, char** argv) {
  std::string factor_path, labels_path;
  DetectionOptions options;
  for (int i = 0; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "doa-eval detection: %s needs a value\n%s", flag.c_str(), kUsage);
      return 2;
    }
    const std::string value = argv[++i];
    char* end = nullptr;
    if (flag == "--factor") {
      factor_path = value;
    } else if (flag == "--labels") {
      labels_path = value;
    } else if (flag == "--threshold" || flag == "--max-dt") {
      const double number = std::strtod(value.c_str(), &end);
      if (end == value.c_str() || *end != '\0' || number < 0.0) {
        std::fprintf(stderr, "doa-eval detection: %s must be a number >= 0, got '%s'\n",
                     flag.c_str(), value.c_str());
        return 2;
      }
      (flag == "--threshold" ? options.threshold : options.max_dt_s) = number;
    } else {
      std::fprintf(stderr, "doa-eval detection: unknown option %s\n%s", flag.c_str(), kUsage);
      return 2;
    }
  }
  if (factor_path.empty() || labels_path.empty()) {
    std::fprintf(stderr, "doa-eval detection: --factor and --labels are required\n%s", kUsage);
    return 2;
  }
  auto factors = ReadFactorCsv(factor_path);
  if (!factors) {
    std::fprintf(stderr, "doa-eval detection: %s\n", factors.error().message.c_str());
    return 1;
  }
  auto rows = sim::ReadLabelsCsv(labels_path);
  if (!rows) {
    std::fprintf(stderr, "doa-eval detection: %s\n", rows.error().message.c_str());
    return 1;
  }
  std::vector<LabelPoint> labels;
  labels.reserve(rows->size());
  std::size_t degenerate = 0;
  for (const sim::LabelRow& row : *rows) {
    labels.push_back({row.stamp_ns, row.degenerate});
    degenerate += row.degenerate ? 1 : 0;
  }
  const DetectionResult r = EvaluateDetection(*factors, labels, options);
  if (r.matched == 0) {
    std::fprintf(stderr, "doa-eval detection: no factor row has a label within %.3f s\n",
                 options.max_dt_s);
    return 1;
  }
  std::printf(
      "detection: %zu factor rows matched to labels (%zu unmatched); labels %zu, %zu "
      "degenerate\n",
      r.matched, r.unmatched, labels.size(), degenerate);
  std::printf("              label=1   label=0\n");
  std::printf("a > %.2f    %9zu %9zu\n", options.threshold, r.true_positive, r.false_positive);
  std::printf("a <= %.2f   %9zu %9zu\n", options.threshold, r.false_negative, r.true_negative);
  std::printf(
      "detection_ratio=%.4f matched=%zu true_positive=%zu true_negative=%zu false_positive=%zu "
      "false_negative=%zu threshold=%.3f\n",
      r.success_ratio(), r.matched, r.true_positive, r.true_negative, r.false_positive,
      r.false_negative, options.threshold);
  return 0;
}

}  // namespace doa::eval
