#include "tools/eval/ate_metric.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace doa::eval {
namespace {

ErrorStats Stats(const std::vector<MatchedPose>& poses, bool aligned) {
  ErrorStats s;
  double sum = 0.0;
  double sum_sq = 0.0;
  for (const MatchedPose& p : poses) {
    const Pose2D& e = aligned ? p.aligned : p.shared_start;
    const double dx = e.x_m - p.truth.x_m;
    const double dy = e.y_m - p.truth.y_m;
    const double d = std::hypot(dx, dy);
    sum += d;
    sum_sq += d * d;
    s.max_m = std::max(s.max_m, d);
    s.max_x_m = std::max(s.max_x_m, std::abs(dx));
    s.max_y_m = std::max(s.max_y_m, std::abs(dy));
  }
  const double n = static_cast<double>(poses.size());
  s.mean_m = sum / n;
  s.rmse_m = std::sqrt(sum_sq / n);
  return s;
}

}  // namespace

bool GroundTruthAt(const Trajectory& gt, double stamp_s, const AteOptions& options, Pose2D& out) {
  if (gt.empty()) return false;
  const auto after = std::lower_bound(gt.begin(), gt.end(), stamp_s,
                                      [](const StampedPose& p, double t) { return p.stamp_s < t; });
  if (after != gt.end() && after->stamp_s == stamp_s) {
    out = after->pose;
    return true;
  }
  if (after != gt.begin() && after != gt.end()) {
    const StampedPose& a = *std::prev(after);
    const StampedPose& b = *after;
    if (b.stamp_s - a.stamp_s <= options.max_interpolation_gap_s) {
      out = Interpolate(a.pose, b.pose, (stamp_s - a.stamp_s) / (b.stamp_s - a.stamp_s));
      return true;
    }
  }
  // Nearest sample within max_dt_s.
  const StampedPose* best = nullptr;
  if (after != gt.end()) best = &*after;
  if (after != gt.begin()) {
    const StampedPose* before = &*std::prev(after);
    if (best == nullptr || stamp_s - before->stamp_s < best->stamp_s - stamp_s) best = before;
  }
  if (best == nullptr || std::abs(best->stamp_s - stamp_s) > options.max_dt_s) return false;
  out = best->pose;
  return true;
}

Pose2D FitSe2(const std::vector<Pose2D>& a, const std::vector<Pose2D>& b) {
  // Horn / Umeyama in 2D: centre both point sets, the rotation angle is atan2 of the summed
  // cross and dot products, the translation maps the centroids.
  const double n = static_cast<double>(a.size());
  double ax = 0, ay = 0, bx = 0, by = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ax += a[i].x_m;
    ay += a[i].y_m;
    bx += b[i].x_m;
    by += b[i].y_m;
  }
  ax /= n;
  ay /= n;
  bx /= n;
  by /= n;
  double dot = 0.0;
  double cross = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double px = a[i].x_m - ax, py = a[i].y_m - ay;
    const double qx = b[i].x_m - bx, qy = b[i].y_m - by;
    dot += px * qx + py * qy;
    cross += px * qy - py * qx;
  }
  const double yaw = std::atan2(cross, dot);
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {bx - (c * ax - s * ay), by - (s * ax + c * ay), yaw};
}

Result<AteResult> EvaluateAte(const Trajectory& estimate, const Trajectory& gt,
                              const AteOptions& options) {
  AteResult result;
  std::vector<Pose2D> est_raw, truth;
  std::vector<double> stamps;
  for (const StampedPose& e : estimate) {
    Pose2D g;
    if (!GroundTruthAt(gt, e.stamp_s, options, g)) {
      ++result.unmatched;
      continue;
    }
    est_raw.push_back(e.pose);
    truth.push_back(g);
    stamps.push_back(e.stamp_s);
  }
  result.matched = est_raw.size();
  if (result.matched < 2) {
    return Error{"only " + std::to_string(result.matched) + " of " +
                 std::to_string(estimate.size()) +
                 " poses have ground truth at their stamp (different clocks?)"};
  }
  // Shared start: T·est_0 = gt_0.
  const Pose2D start = Compose(truth.front(), Inverse(est_raw.front()));
  result.alignment = FitSe2(est_raw, truth);
  result.poses.reserve(result.matched);
  for (std::size_t i = 0; i < result.matched; ++i) {
    result.poses.push_back(
        {stamps[i], truth[i], Compose(start, est_raw[i]), Compose(result.alignment, est_raw[i])});
    if (i > 0) {
      result.path_length_m +=
          std::hypot(truth[i].x_m - truth[i - 1].x_m, truth[i].y_m - truth[i - 1].y_m);
    }
  }
  result.shared_start = Stats(result.poses, /*aligned=*/false);
  result.aligned = Stats(result.poses, /*aligned=*/true);

  // RPE over rpe_delta_m of ground-truth path, two pointers over the cumulative length.
  std::vector<double> along(result.matched, 0.0);
  for (std::size_t i = 1; i < result.matched; ++i) {
    along[i] =
        along[i - 1] + std::hypot(truth[i].x_m - truth[i - 1].x_m, truth[i].y_m - truth[i - 1].y_m);
  }
  double sum = 0.0, sum_sq = 0.0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < result.matched; ++i) {
    j = std::max(j, i + 1);
    while (j < result.matched && along[j] - along[i] < options.rpe_delta_m) ++j;
    if (j >= result.matched) break;
    const Pose2D dt = Between(truth[i], truth[j]);
    const Pose2D de = Between(est_raw[i], est_raw[j]);
    const double err = std::hypot(dt.x_m - de.x_m, dt.y_m - de.y_m);
    sum += err;
    sum_sq += err * err;
    result.rpe_max_m = std::max(result.rpe_max_m, err);
    ++result.rpe_pairs;
  }
  if (result.rpe_pairs > 0) {
    result.rpe_mean_m = sum / static_cast<double>(result.rpe_pairs);
    result.rpe_rmse_m = std::sqrt(sum_sq / static_cast<double>(result.rpe_pairs));
  }
  return result;
}

}  // namespace doa::eval
