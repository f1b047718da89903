// doa-eval detection --factor factor.csv --labels labels.csv [--threshold 0.75] [--max-dt S]
// The degeneracy detection success ratio (tools/eval/detection_metric.h). Last stdout line:
//   detection_ratio=X matched=N true_positive=N true_negative=N false_positive=N
//   false_negative=N threshold=X
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "sim/labels_csv.h"
#include "tools/eval/detection_metric.h"
#include "tools/eval/subcommands.h"

namespace doa::eval {
namespace {

struct DetectionArgs {
  std::string factor_path;
  std::string labels_path;
  DetectionOptions options;
};

int RunDetection(const DetectionArgs& args) {
  auto factors = ReadFactorCsv(args.factor_path);
  if (!factors) {
    std::fprintf(stderr, "doa-eval detection: %s\n", factors.error().message.c_str());
    return 1;
  }
  auto rows = sim::ReadLabelsCsv(args.labels_path);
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
  const DetectionResult r = EvaluateDetection(*factors, labels, args.options);
  if (r.matched == 0) {
    std::fprintf(stderr, "doa-eval detection: no factor row has a label within %.3f s\n",
                 args.options.max_dt_s);
    return 1;
  }
  std::printf(
      "detection: %zu factor rows matched to labels (%zu unmatched); labels %zu, %zu "
      "degenerate\n",
      r.matched, r.unmatched, labels.size(), degenerate);
  std::printf("              label=1   label=0\n");
  std::printf("a > %.2f    %9zu %9zu\n", args.options.threshold, r.true_positive, r.false_positive);
  std::printf("a <= %.2f   %9zu %9zu\n", args.options.threshold, r.false_negative, r.true_negative);
  std::printf(
      "detection_ratio=%.4f matched=%zu true_positive=%zu true_negative=%zu false_positive=%zu "
      "false_negative=%zu threshold=%.3f\n",
      r.success_ratio(), r.matched, r.true_positive, r.true_negative, r.false_positive,
      r.false_negative, args.options.threshold);
  return 0;
}

}  // namespace

cli::Subcommand AddDetection(CLI::App& doa_eval) {
  auto args = std::make_shared<DetectionArgs>();
  CLI::App* app = doa_eval.add_subcommand(
      "detection", "Degeneracy detection success ratio of factor.csv against labels.csv.");
  app->add_option("--factor", args->factor_path,
                  "factor series `t,a[,source]` (doa-offline's factor.csv)")
      ->required();
  app->add_option("--labels", args->labels_path,
                  "ground-truth labels `stamp_s,degenerate,eigen_ratio` (labels.csv)")
      ->required();
  app->add_option("--threshold", args->options.threshold,
                  "a > X counts as detected degenerate (the paper's 0.75)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--max-dt", args->options.max_dt_s, "largest factor-to-label time difference, s")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  return {app, [args] { return RunDetection(*args); }};
}

}  // namespace doa::eval
