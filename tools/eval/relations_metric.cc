#include "tools/eval/relations_metric.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>
#include <unordered_map>

namespace doa::eval {

namespace {

// Stamps are printed with 6 decimals in both files; round to whole µs.
std::int64_t ToMicroseconds(double stamp_s) { return std::llround(stamp_s * 1e6); }

struct MeanStd {
  double sum = 0.0;
  double sum_sq = 0.0;
  std::size_t n = 0;
  void Add(double v) {
    sum += v;
    sum_sq += v * v;
    ++n;
  }
  double Mean() const { return n > 0 ? sum / static_cast<double>(n) : 0.0; }
  double MeanSquare() const { return n > 0 ? sum_sq / static_cast<double>(n) : 0.0; }
  double Std() const {
    const double m = Mean();
    return n > 0 ? std::sqrt(std::max(0.0, MeanSquare() - m * m)) : 0.0;
  }
};

}  // namespace

Result<std::vector<Relation>> ParseRelations(const std::string& text, const std::string& source) {
  std::vector<Relation> relations;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    double v[8];
    for (double& value : v) {
      if (!(fields >> value) || !std::isfinite(value)) {
        return Error{fmt::format("{}:{}: expected 8 numbers `t1 t2 dx dy dz roll pitch yaw`",
                                 source, line_no)};
      }
    }
    relations.push_back({ToMicroseconds(v[0]), ToMicroseconds(v[1]), {v[2], v[3], v[7]}});
  }
  return relations;
}

Result<std::vector<Relation>> ReadRelationsFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{fmt::format("{}: cannot open", path)};
  std::stringstream text;
  text << in.rdbuf();
  return ParseRelations(text.str(), path);
}

RelationsResult EvaluateRelations(const Trajectory& trajectory,
                                  const std::vector<Relation>& relations,
                                  const RelationsOptions& options) {
  // Poses sorted by stamp (µs); a stamp is matched to the nearest one within the tolerance.
  std::vector<std::pair<std::int64_t, Pose2D>> by_stamp;
  by_stamp.reserve(trajectory.size());
  for (const StampedPose& p : trajectory) by_stamp.emplace_back(ToMicroseconds(p.stamp_s), p.pose);
  std::stable_sort(by_stamp.begin(), by_stamp.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  const std::int64_t tolerance_us = std::llround(options.max_stamp_difference_s * 1e6);
  auto nearest = [&](std::int64_t t_us) -> const Pose2D* {
    auto it = std::lower_bound(by_stamp.begin(), by_stamp.end(), t_us,
                               [](const auto& p, std::int64_t t) { return p.first < t; });
    const Pose2D* best = nullptr;
    std::int64_t best_dt = tolerance_us + 1;
    if (it != by_stamp.end() && it->first - t_us < best_dt) {
      best_dt = it->first - t_us;
      best = &it->second;
    }
    if (it != by_stamp.begin() && t_us - std::prev(it)->first < best_dt) {
      best = &std::prev(it)->second;
    }
    return best;
  };
  MeanStd trans;
  MeanStd rot;
  RelationsResult result;
  for (const Relation& r : relations) {
    const Pose2D* a = nearest(r.t1_us);
    const Pose2D* b = nearest(r.t2_us);
    if (a == nullptr || b == nullptr) {
      ++result.unmatched;
      continue;
    }
    const Pose2D estimated = Between(*a, *b);
    const Pose2D error = Between(r.delta, estimated);
    trans.Add(std::hypot(error.x_m, error.y_m));
    rot.Add(std::abs(error.yaw_rad) * 180.0 / std::numbers::pi);
  }
  result.relations = trans.n;
  result.trans_abs_mean_m = trans.Mean();
  result.trans_abs_std_m = trans.Std();
  result.rot_abs_mean_deg = rot.Mean();
  result.rot_abs_std_deg = rot.Std();
  result.trans_sq_mean_m2 = trans.MeanSquare();
  result.rot_sq_mean_deg2 = rot.MeanSquare();
  return result;
}

}  // namespace doa::eval
