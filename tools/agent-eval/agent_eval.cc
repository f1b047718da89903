#include "tools/agent-eval/agent_eval.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <thread>

#include "common/monotonic_clock.h"
#include "nn/factor_source/network_source.h"
#include "sim/simulator.h"
#include "slam/degeneracy_source.h"
#include "slam/particle_filter.h"
#include "tools/agent-eval/seed_summary.h"
#include "tools/eval/ate_metric.h"
#include "tools/eval/detection_metric.h"

namespace doa::agent_eval {

std::vector<std::string> AllMethods() {
  return {"odometry", "along-track", "off", "hessian", "network", "network-fixed", "oracle"};
}

bool IsFilterMethod(const std::string& method) {
  return method != "odometry" && method != "along-track";
}

namespace {

struct Recording {
  sim::Scenario scenario;
  std::uint64_t seed = 0;
  std::vector<sim::SimFrame> frames;
  Trajectory truth;  // one pose per frame, at the frame's stamp
};

Result<std::unique_ptr<Recording>> Record(const std::string& name, std::uint64_t seed) {
  Result<sim::Scenario> scenario = sim::LoadScenario(name);
  if (!scenario) return scenario.error();
  auto rec = std::make_unique<Recording>();
  rec->scenario = std::move(*scenario);
  rec->seed = seed == 0 ? rec->scenario.seed : seed;
  Result<std::unique_ptr<sim::Simulator>> sim = sim::Simulator::Create(rec->scenario, rec->seed);
  if (!sim) return Error{name + ": " + sim.error().message};
  auto frame = std::make_unique<sim::SimFrame>();
  while ((*sim)->Next(*frame)) {
    rec->frames.push_back(*frame);
    rec->truth.push_back({NsToSeconds(frame->stamp_ns), frame->true_pose});
  }
  if (rec->frames.size() < 2) return Error{name + ": the simulator produced fewer than 2 scans"};
  return rec;
}

Result<std::unique_ptr<slam::DegeneracySource>> MakeSource(const std::string& method,
                                                           const EvalOptions& options,
                                                           const Recording& rec) {
  if (method == "off") return std::unique_ptr<slam::DegeneracySource>(new slam::OffSource());
  if (method == "hessian") {
    return std::unique_ptr<slam::DegeneracySource>(new slam::HessianSource(0.7));
  }
  if (method == "oracle") {
    std::vector<slam::DegeneracyLabel> labels;
    for (const sim::SimFrame& f : rec.frames)
      labels.push_back({f.stamp_ns, f.degenerate, f.eigen_ratio});
    return std::unique_ptr<slam::DegeneracySource>(
        new slam::OracleSource(std::move(labels), options.oracle_factor));
  }
  if (method == "network" || method == "network-fixed") {
    nn::NetworkSourceOptions o;
    o.weights_path = options.weights_path;
    o.engine = method == "network" ? nn::EngineKind::kFloat : nn::EngineKind::kFixed;
    Result<std::unique_ptr<nn::NetworkSource>> s = nn::NetworkSource::Create(o);
    if (!s) return s.error();
    return std::unique_ptr<slam::DegeneracySource>(std::move(*s));
  }
  return Error{fmt::format(
      "unknown method '{}' (odometry|along-track|off|hessian|network|network-fixed|oracle)",
      method)};
}

// The wheel odometry at every scan (the frames' odometry poses, what doa-sim odometry decodes
// from a replay's CAN frames), or the along-track limit: the odometry's position error kept
// only along the ground-truth path's direction, nothing across it and no heading error — what
// the best fusion in a featureless corridor could reach (the scan fixes the lateral position
// and the heading, the wheels the position along the corridor). Both start on the first
// ground-truth pose, as the shared-start ATE puts every estimate.
Trajectory BaselineTrajectory(const std::string& method, const Recording& rec) {
  Trajectory out;
  out.reserve(rec.frames.size());
  const Pose2D start =
      Compose(rec.frames.front().true_pose, Inverse(rec.frames.front().odometry_pose));
  for (const sim::SimFrame& f : rec.frames) {
    const Pose2D odometry = Compose(start, f.odometry_pose);
    Pose2D pose = odometry;
    if (method == "along-track") {
      const Pose2D& truth = f.true_pose;
      const double tx = std::cos(truth.yaw_rad);
      const double ty = std::sin(truth.yaw_rad);
      const double along = (odometry.x_m - truth.x_m) * tx + (odometry.y_m - truth.y_m) * ty;
      pose = {truth.x_m + along * tx, truth.y_m + along * ty, truth.yaw_rad};
    }
    out.push_back({NsToSeconds(f.stamp_ns), pose});
  }
  return out;
}

Result<MethodResult> RunBaseline(const std::string& method, const Recording& rec) {
  MethodResult r;
  r.scenario = rec.scenario.name;
  r.seed = rec.seed;
  r.method = method;
  Result<eval::AteResult> ate = eval::EvaluateAte(BaselineTrajectory(method, rec), rec.truth);
  if (!ate) return Error{fmt::format("{} {}: {}", rec.scenario.name, method, ate.error().message)};
  r.ate_rmse_m = ate->shared_start.rmse_m;
  r.max_x_m = ate->shared_start.max_x_m;
  r.max_y_m = ate->shared_start.max_y_m;
  return r;
}

Result<MethodResult> RunMethod(const std::string& method, const EvalOptions& options,
                               const Recording& rec) {
  if (!IsFilterMethod(method)) return RunBaseline(method, rec);
  Result<std::unique_ptr<slam::DegeneracySource>> source = MakeSource(method, options, rec);
  if (!source) return source.error();
  slam::FilterConfig config = train::SimulationFilterConfig(rec.scenario, options.filter);
  config.keep_trajectory = true;
  if (options.fusion_score_tolerance >= 0.0) {
    config.fusion_score_tolerance = options.fusion_score_tolerance;
  }
  if (options.fusion) config.fusion = *options.fusion;
  if (method == "hessian") config.matcher.compute_hessian = true;
  Result<std::unique_ptr<slam::ParticleFilter>> filter =
      slam::ParticleFilter::Create(config, options.filter_seed);
  if (!filter) return filter.error();
  MethodResult r;
  r.scenario = rec.scenario.name;
  r.seed = rec.seed;
  r.method = method;
  std::vector<eval::FactorRow> factors;
  std::vector<eval::LabelPoint> labels;
  double a_sum = 0.0;
  std::uint64_t degenerate = 0;
  const std::int64_t t0 = MonotonicNowNs();
  for (const sim::SimFrame& f : rec.frames) {
    labels.push_back({f.stamp_ns, f.degenerate});
    double a = 0.0;
    if ((*filter)->ProcessReading(f.scan, f.odometry_pose, **source, &a)) {
      factors.push_back({f.stamp_ns, a});
      a_sum += a;
      degenerate += f.degenerate ? 1 : 0;
    }
  }
  const std::int64_t t1 = MonotonicNowNs();
  r.updates = factors.size();
  r.ms_per_update =
      r.updates > 0 ? static_cast<double>(t1 - t0) * 1e-6 / static_cast<double>(r.updates) : 0.0;
  r.mean_a = r.updates > 0 ? a_sum / static_cast<double>(r.updates) : 0.0;
  r.degenerate_fraction =
      r.updates > 0 ? static_cast<double>(degenerate) / static_cast<double>(r.updates) : 0.0;
  const slam::FilterStats stats = (*filter)->Stats();
  r.fused_per_update = stats.updates > 0 ? static_cast<double>(stats.fused_chosen) /
                                               static_cast<double>(stats.updates)
                                         : 0.0;
  Trajectory estimate = (*filter)->BestTrajectory();
  std::stable_sort(
      estimate.begin(), estimate.end(),
      [](const StampedPose& a, const StampedPose& b) { return a.stamp_s < b.stamp_s; });
  Result<eval::AteResult> ate = eval::EvaluateAte(estimate, rec.truth);
  if (!ate) return Error{fmt::format("{} {}: {}", rec.scenario.name, method, ate.error().message)};
  r.ate_rmse_m = ate->shared_start.rmse_m;
  r.max_x_m = ate->shared_start.max_x_m;
  r.max_y_m = ate->shared_start.max_y_m;
  eval::DetectionOptions detection;
  detection.threshold = options.detection_threshold;
  r.detection_ratio = eval::EvaluateDetection(factors, labels, detection).success_ratio();
  return r;
}

}  // namespace

Result<std::vector<MethodResult>> RunEvaluation(const EvalOptions& options) {
  std::vector<MethodResult> results;
  for (const std::string& name : options.scenarios) {
    for (const std::uint64_t seed : options.seeds) {
      Result<std::unique_ptr<Recording>> rec = Record(name, seed);
      if (!rec) return rec.error();
      const std::size_t n = options.methods.size();
      std::vector<Result<MethodResult>> out(n, Error{"not run"});
      const std::size_t threads = static_cast<std::size_t>(std::max(1, options.threads));
      std::vector<std::thread> pool;
      for (std::size_t w = 0; w < threads; ++w) {
        pool.emplace_back([&, w] {
          for (std::size_t m = w; m < n; m += threads) {
            out[m] = RunMethod(options.methods[m], options, **rec);
          }
        });
      }
      for (std::thread& t : pool) t.join();
      for (Result<MethodResult>& r : out) {
        if (!r) return r.error();
        if (options.progress) {
          std::fprintf(stderr, "agent-eval: %s seed %llu %-13s ATE %.3f m  detect %.3f  a %.3f\n",
                       r->scenario.c_str(), static_cast<unsigned long long>(r->seed),
                       r->method.c_str(), r->ate_rmse_m, r->detection_ratio, r->mean_a);
        }
        results.push_back(*r);
      }
    }
  }
  return results;
}

std::string FormatTables(const std::vector<MethodResult>& results) {
  std::vector<std::string> methods;
  std::vector<std::uint64_t> seeds;
  for (const MethodResult& r : results) {
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end()) {
      methods.push_back(r.method);
    }
  }
  // Group by (scenario, seed) in order of appearance.
  std::vector<std::pair<std::string, std::uint64_t>> keys;
  for (const MethodResult& r : results) {
    const std::pair<std::string, std::uint64_t> k{r.scenario, r.seed};
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  }
  auto find = [&](const std::pair<std::string, std::uint64_t>& k, const std::string& m) {
    return FindResult(results, k.first, k.second, m);
  };
  std::string out =
      "ATE RMSE / max |x| / max |y| in metres (shared start); detection = success "
      "ratio of a > 0.75 against the labels\n\n| scenario | seed |";
  std::string rule = "|---|---|";
  for (const std::string& m : methods) {
    out += fmt::format(" {} ATE | max x | max y |", m);
    rule += "---|---|---|";
  }
  for (const std::string& m : methods) {
    if (DecidesDegeneracy(m)) {
      out += fmt::format(" {} detect |", m);
      rule += "---|";
    }
  }
  out += "\n" + rule + "\n";
  for (const auto& k : keys) {
    out += fmt::format("| {} | {} |", k.first, k.second);
    for (const std::string& m : methods) {
      const MethodResult* r = find(k, m);
      out += r ? fmt::format(" {:.3f} | {:.3f} | {:.3f} |", r->ate_rmse_m, r->max_x_m, r->max_y_m)
               : " – | – | – |";
    }
    for (const std::string& m : methods) {
      if (!DecidesDegeneracy(m)) continue;
      const MethodResult* r = find(k, m);
      out += r ? fmt::format(" {:.3f} |", r->detection_ratio) : " – |";
    }
    out += "\n";
  }
  // Change of ATE against GMapping (off), per method.
  out += "\nATE change relative to off (negative = better)\n\n| scenario | seed |";
  rule = "|---|---|";
  for (const std::string& m : methods) {
    if (m == "off") continue;
    out += fmt::format(" {} |", m);
    rule += "---|";
  }
  out += "\n" + rule + "\n";
  for (const auto& k : keys) {
    const MethodResult* off = find(k, "off");
    out += fmt::format("| {} | {} |", k.first, k.second);
    for (const std::string& m : methods) {
      if (m == "off") continue;
      const MethodResult* r = find(k, m);
      out += (r && off && off->ate_rmse_m > 0.0)
                 ? fmt::format(" {:+.1f} % |", 100.0 * (r->ate_rmse_m / off->ate_rmse_m - 1.0))
                 : " – |";
    }
    out += "\n";
  }
  // Several seeds: the pooled view the targets are judged on (seed_summary.h says why).
  const std::string over_seeds = FormatSeedSummary(SummariseOverSeeds(results));
  if (!over_seeds.empty()) out += "\n" + over_seeds;
  return out;
}

std::string FormatCsv(const std::vector<MethodResult>& results) {
  std::string out =
      "scenario,seed,method,ate_rmse_m,max_x_m,max_y_m,detection_ratio,mean_a,"
      "degenerate_fraction,updates,fused_per_update,ms_per_update\n";
  for (const MethodResult& r : results) {
    out += fmt::format("{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{},{:.3f},{:.2f}\n",
                       r.scenario, r.seed, r.method, r.ate_rmse_m, r.max_x_m, r.max_y_m,
                       r.detection_ratio, r.mean_a, r.degenerate_fraction, r.updates,
                       r.fused_per_update, r.ms_per_update);
  }
  return out;
}

}  // namespace doa::agent_eval
