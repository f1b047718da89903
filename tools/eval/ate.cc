// doa-eval ate --traj FILE.tum --gt FILE.tum [--max-dt S] [--rpe-delta M] [--errors-out CSV]
// Absolute trajectory error, shared start and SE(2)-aligned, and RPE (tools/eval/ate_metric.h
// says how poses are associated and aligned). Last stdout line:
//   ate_rmse_m=X ate_aligned_rmse_m=X max_x_m=X max_y_m=X rpe_1m_m=X
// (ate_rmse_m and max_x/y_m are the shared-start errors; rpe_1m_m is the RPE RMSE over
// --rpe-delta, 1 m by default).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>

#include "common/atomic_file.h"
#include "common/tum_trajectory.h"
#include "tools/eval/ate_metric.h"
#include "tools/eval/subcommands.h"

namespace doa::eval {
namespace {

struct AteArgs {
  std::string traj_path;
  std::string gt_path;
  std::string errors_path;
  AteOptions options;
};

std::string ErrorsCsv(const AteResult& r) {
  std::string csv =
      "t,x_gt,y_gt,yaw_gt,x_est,y_est,yaw_est,x_aligned,y_aligned,yaw_aligned,err_m,"
      "err_aligned_m\n";
  char line[400];
  for (const MatchedPose& p : r.poses) {
    const double err =
        std::hypot(p.shared_start.x_m - p.truth.x_m, p.shared_start.y_m - p.truth.y_m);
    const double err_aligned = std::hypot(p.aligned.x_m - p.truth.x_m, p.aligned.y_m - p.truth.y_m);
    std::snprintf(line, sizeof line,
                  "%.6f,%.4f,%.4f,%.5f,%.4f,%.4f,%.5f,%.4f,%.4f,%.5f,%.4f,%.4f\n", p.stamp_s,
                  p.truth.x_m, p.truth.y_m, p.truth.yaw_rad, p.shared_start.x_m, p.shared_start.y_m,
                  p.shared_start.yaw_rad, p.aligned.x_m, p.aligned.y_m, p.aligned.yaw_rad, err,
                  err_aligned);
    csv += line;
  }
  return csv;
}

int RunAte(const AteArgs& args) {
  auto traj = ReadTumFile(args.traj_path);
  if (!traj) {
    std::fprintf(stderr, "doa-eval ate: %s\n", traj.error().message.c_str());
    return 1;
  }
  auto gt = ReadTumFile(args.gt_path);
  if (!gt) {
    std::fprintf(stderr, "doa-eval ate: %s\n", gt.error().message.c_str());
    return 1;
  }
  auto result = EvaluateAte(*traj, *gt, args.options);
  if (!result) {
    std::fprintf(stderr, "doa-eval ate: %s: %s\n", args.traj_path.c_str(),
                 result.error().message.c_str());
    return 1;
  }
  const AteResult& r = *result;
  std::printf("ate: %zu poses matched, %zu without ground truth; ground-truth path %.2f m\n",
              r.matched, r.unmatched, r.path_length_m);
  std::printf("%-14s %9s %9s %9s %9s %9s\n", "", "rmse_m", "mean_m", "max_m", "max_x_m", "max_y_m");
  for (const auto& [name, s] :
       {std::pair{"shared start", r.shared_start}, std::pair{"SE(2) aligned", r.aligned}}) {
    std::printf("%-14s %9.4f %9.4f %9.4f %9.4f %9.4f\n", name, s.rmse_m, s.mean_m, s.max_m,
                s.max_x_m, s.max_y_m);
  }
  std::printf("rpe over %.2f m: rmse %.4f m, mean %.4f m, max %.4f m (%zu pairs)\n",
              args.options.rpe_delta_m, r.rpe_rmse_m, r.rpe_mean_m, r.rpe_max_m, r.rpe_pairs);
  if (!args.errors_path.empty()) {
    if (Status s = WriteFileAtomically(args.errors_path, ErrorsCsv(r)); !s) {
      std::fprintf(stderr, "doa-eval ate: %s\n", s.error().message.c_str());
      return 1;
    }
  }
  std::printf("ate_rmse_m=%.4f ate_aligned_rmse_m=%.4f max_x_m=%.4f max_y_m=%.4f rpe_1m_m=%.4f\n",
              r.shared_start.rmse_m, r.aligned.rmse_m, r.shared_start.max_x_m,
              r.shared_start.max_y_m, r.rpe_rmse_m);
  return 0;
}

}  // namespace

cli::Subcommand AddAte(CLI::App& doa_eval) {
  auto args = std::make_shared<AteArgs>();
  CLI::App* app = doa_eval.add_subcommand(
      "ate",
      "Absolute trajectory error (shared start and SE(2)-aligned) and RPE against ground truth.");
  app->add_option("--traj", args->traj_path, "estimated trajectory (TUM)")->required();
  app->add_option("--gt", args->gt_path, "ground truth (TUM), e.g. a replay folder's gt.tum")
      ->required();
  app->add_option("--max-dt", args->options.max_dt_s,
                  "nearest-sample tolerance when the ground truth cannot be interpolated, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app->add_option("--max-gap", args->options.max_interpolation_gap_s,
                  "interpolate between ground-truth samples at most this far apart, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app->add_option("--rpe-delta", args->options.rpe_delta_m,
                  "RPE distance along the ground-truth path, m")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app->add_option("--errors-out", args->errors_path,
                  "per-pose errors (CSV): t, ground truth, shared-start and aligned estimates");
  return {app, [args] { return RunAte(*args); }};
}

}  // namespace doa::eval
