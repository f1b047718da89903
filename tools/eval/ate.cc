// doa-eval ate --traj FILE.tum --gt FILE.tum [--max-dt S] [--rpe-delta M] [--errors-out CSV]
// Absolute trajectory error, shared start and SE(2)-aligned, and RPE (tools/eval/ate_metric.h
// says how poses are associated and aligned). Last stdout line:
//   ate_rmse_m=X ate_aligned_rmse_m=X max_x_m=X max_y_m=X rpe_1m_m=X
// (ate_rmse_m and max_x/y_m are the shared-start errors; rpe_1m_m is the RPE RMSE over
// --rpe-delta, 1 m by default).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

#include "common/atomic_file.h"
#include "common/tum_trajectory.h"
#include "tools/eval/ate_metric.h"
#include "tools/eval/subcommands.h"

namespace doa::eval {
namespace {

constexpr const char* kUsage =
    "usage: doa-eval ate --traj FILE.tum --gt FILE.tum [options]\n"
    "  --traj FILE        estimated trajectory (TUM)\n"
    "  --gt FILE          ground truth (TUM), e.g. a replay folder's gt.tum\n"
    "  --max-dt S         nearest-sample tolerance when the ground truth cannot be interpolated\n"
    "                     (default 0.02)\n"
    "  --max-gap S        interpolate between ground-truth samples at most S apart (default 0.1)\n"
    "  --rpe-delta M      RPE distance along the ground-truth path (default 1.0)\n"
    "  --errors-out CSV   per-pose errors: t, ground truth, shared-start and aligned estimates\n";

bool ParseNumber(const char* text, double& out) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end != text && *end == '\0' && out > 0.0;
}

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

}  // namespace

int RunAte(int argc, char** argv) {
  std::string traj_path, gt_path, errors_path;
  AteOptions options;
  for (int i = 0; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "doa-eval ate: %s needs a value\n%s", flag.c_str(), kUsage);
      return 2;
    }
    const char* value = argv[++i];
    bool ok = true;
    if (flag == "--traj") {
      traj_path = value;
    } else if (flag == "--gt") {
      gt_path = value;
    } else if (flag == "--errors-out") {
      errors_path = value;
    } else if (flag == "--max-dt") {
      ok = ParseNumber(value, options.max_dt_s);
    } else if (flag == "--max-gap") {
      ok = ParseNumber(value, options.max_interpolation_gap_s);
    } else if (flag == "--rpe-delta") {
      ok = ParseNumber(value, options.rpe_delta_m);
    } else {
      std::fprintf(stderr, "doa-eval ate: unknown option %s\n%s", flag.c_str(), kUsage);
      return 2;
    }
    if (!ok) {
      std::fprintf(stderr, "doa-eval ate: %s must be a positive number, got '%s'\n", flag.c_str(),
                   value);
      return 2;
    }
  }
  if (traj_path.empty() || gt_path.empty()) {
    std::fprintf(stderr, "doa-eval ate: --traj and --gt are required\n%s", kUsage);
    return 2;
  }
  auto traj = ReadTumFile(traj_path);
  if (!traj) {
    std::fprintf(stderr, "doa-eval ate: %s\n", traj.error().message.c_str());
    return 1;
  }
  auto gt = ReadTumFile(gt_path);
  if (!gt) {
    std::fprintf(stderr, "doa-eval ate: %s\n", gt.error().message.c_str());
    return 1;
  }
  auto result = EvaluateAte(*traj, *gt, options);
  if (!result) {
    std::fprintf(stderr, "doa-eval ate: %s: %s\n", traj_path.c_str(),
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
              options.rpe_delta_m, r.rpe_rmse_m, r.rpe_mean_m, r.rpe_max_m, r.rpe_pairs);
  if (!errors_path.empty()) {
    if (Status s = WriteFileAtomically(errors_path, ErrorsCsv(r)); !s) {
      std::fprintf(stderr, "doa-eval ate: %s\n", s.error().message.c_str());
      return 1;
    }
  }
  std::printf("ate_rmse_m=%.4f ate_aligned_rmse_m=%.4f max_x_m=%.4f max_y_m=%.4f rpe_1m_m=%.4f\n",
              r.shared_start.rmse_m, r.aligned.rmse_m, r.shared_start.max_x_m,
              r.shared_start.max_y_m, r.rpe_rmse_m);
  return 0;
}

}  // namespace doa::eval
