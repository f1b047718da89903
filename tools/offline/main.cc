// doa-offline: runs the particle filter over a recorded log (CARMEN .clf/.clf.gz, or a replay
// folder's log.clf) and writes the trajectory (TUM, one pose per scan), the degeneracy factor
// series and the best particle's map. Its last line is the machine-readable summary:
//   updates=N scans=N wall_s=X ms_per_update_p50=X ms_per_update_p99=X peak_rss_mb=X
#include <fmt/format.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/monotonic_clock.h"
#include "common/tum_trajectory.h"
#include "slam/map_export.h"
#include "slam/particle_filter.h"
#include "tools/carmen/carmen_reader.h"
#include "tools/offline/cloud_stats_recorder.h"
#include "tools/offline/offline_options.h"
#include "tools/offline/replay_folder_reader.h"
#include "tools/offline/update_trace.h"

namespace {

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

// CPU time of this thread: on a shared machine it is a steadier measure than wall time.
std::int64_t ThreadCpuNs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(p * static_cast<double>(values.size() - 1) + 0.5);
  return values[std::min(rank, values.size() - 1)];
}

double LoadAverage() {
  double load[1] = {0.0};
  return getloadavg(load, 1) == 1 ? load[0] : -1.0;
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "doa-offline: %s\n", message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace doa;
  offline::Options opt;
  if (std::optional<int> code = offline::ParseOptions(argc, argv, opt)) return *code;

  auto sources = offline::DegeneracySources();
  auto entry = slam::FindDegeneracySource(sources, opt.doa);
  if (!entry.ok()) return Fail(entry.error().message);
  if (entry.value()->needs_hessian) opt.filter.matcher.compute_hessian = true;
  if (Status s = offline::LoadOracleLabels(opt); !s.ok()) return Fail(s.error().message);
  auto source = entry.value()->make(opt.source_options);
  if (!source.ok()) return Fail(source.error().message);
  std::unique_ptr<offline::CloudStatsRecorder> recorder;
  if (opt.cloud_stats) recorder = std::make_unique<offline::CloudStatsRecorder>(*source.value());
  slam::DegeneracySource& degeneracy =
      recorder ? static_cast<slam::DegeneracySource&>(*recorder) : *source.value();

  std::unique_ptr<offline::UpdateTrace> trace;
  if (opt.trace_updates) trace = std::make_unique<offline::UpdateTrace>();

  auto filter_or = slam::ParticleFilter::Create(opt.filter, opt.seed);
  if (!filter_or.ok()) return Fail("configuration: " + filter_or.error().message);
  slam::ParticleFilter& filter = *filter_or.value();

  auto reader_or = offline::LogReader::Open(opt.log_path);
  if (!reader_or.ok()) return Fail(reader_or.error().message);
  offline::LogReader& reader = reader_or.value();

  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) return Fail(fmt::format("{}: cannot create: {}", opt.out_dir, ec.message()));

  const bool progress = !opt.quiet && isatty(STDERR_FILENO) != 0;
  auto reading = std::make_unique<carmen::LaserReading>();
  std::vector<double> update_ms;
  std::vector<double> update_cpu_ms;
  std::string factor_csv = "t,a,source\n";
  const std::int64_t start_ns = MonotonicNowNs();
  std::int64_t last_progress_ns = start_ns;
  std::size_t scans = 0;
  for (;;) {
    auto next = reader.Next(*reading);
    if (!next.ok()) return Fail(next.error().message);
    if (!next.value()) break;
    ++scans;
    const std::int64_t t0 = MonotonicNowNs();
    const std::int64_t c0 = ThreadCpuNs();
    double a = 0.0;
    // ProcessReading's two phases, so that --trace-updates sees the record and the outcome.
    const bool updated = filter.AddReading(reading->scan, reading->odometry);
    if (updated) {
      const slam::UpdateOutcome outcome =
          filter.CompleteUpdate(degeneracy.FactorFor(filter.PendingUpdate()));
      a = outcome.degeneracy_factor;
      if (trace) trace->Add(filter.PendingUpdate(), outcome);
    }
    if (updated) {
      update_ms.push_back(static_cast<double>(MonotonicNowNs() - t0) * 1e-6);
      update_cpu_ms.push_back(static_cast<double>(ThreadCpuNs() - c0) * 1e-6);
      factor_csv += fmt::format("{:.6f},{:.6f},{}\n", NsToSeconds(reading->scan.first_stamp_ns), a,
                                degeneracy.Name());
    }
    if (progress && t0 - last_progress_ns > 500'000'000) {
      last_progress_ns = t0;
      std::fprintf(stderr, "\rscans %zu  updates %zu  %.1f ms/update (last)   ", scans,
                   update_ms.size(), update_ms.empty() ? 0.0 : update_ms.back());
    }
    if (opt.max_scans > 0 && scans >= opt.max_scans) break;
  }
  if (progress) std::fputs("\n", stderr);
  const double wall_s = static_cast<double>(MonotonicNowNs() - start_ns) * 1e-9;

  Trajectory trajectory = filter.BestTrajectory();
  // TUM consumers expect increasing time; poses keep their own stamps (stable for equal ones).
  std::stable_sort(
      trajectory.begin(), trajectory.end(),
      [](const StampedPose& a, const StampedPose& b) { return a.stamp_s < b.stamp_s; });
  if (Status s = WriteTumFile(opt.out_dir + "/trajectory.tum", trajectory); !s.ok()) {
    return Fail(s.error().message);
  }
  if (Status s = WriteFileAtomically(opt.out_dir + "/factor.csv", factor_csv); !s.ok()) {
    return Fail(s.error().message);
  }
  if (recorder) {
    if (Status s = WriteFileAtomically(opt.out_dir + "/clouds.csv", recorder->csv()); !s.ok()) {
      return Fail(s.error().message);
    }
  }
  if (trace) {
    if (Status s = WriteFileAtomically(opt.out_dir + "/updates.csv", trace->csv()); !s.ok()) {
      return Fail(s.error().message);
    }
  }
  if (!opt.no_map) {
    if (Status s = slam::WriteMapFiles(filter.BestMap(), opt.out_dir + "/map"); !s.ok()) {
      return Fail(s.error().message);
    }
  }
  const slam::FilterStats stats = filter.Stats();
  std::printf(
      "log=%s particles=%d seed=%llu doa=%s resamples=%llu mean_neff=%.2f "
      "stamps_backwards=%zu tiles=%zu evaluations_per_match=%.1f cpu_ms_per_update_p50=%.2f "
      "cpu_ms_per_update_p99=%.2f load_avg_1m=%.2f\n",
      opt.log_path.c_str(), opt.filter.particles, static_cast<unsigned long long>(opt.seed),
      opt.doa.c_str(), static_cast<unsigned long long>(stats.resamples),
      stats.updates > 0 ? stats.neff_sum / static_cast<double>(stats.updates) : 0.0,
      reader.stamps_backwards(), stats.tiles_allocated,
      stats.updates > 0 ? static_cast<double>(stats.match_evaluations) /
                              static_cast<double>(stats.updates * filter.ParticleCount())
                        : 0.0,
      Percentile(update_cpu_ms, 0.5), Percentile(update_cpu_ms, 0.99), LoadAverage());
  std::printf(
      "updates=%zu scans=%zu wall_s=%.2f ms_per_update_p50=%.2f ms_per_update_p99=%.2f "
      "peak_rss_mb=%.1f\n",
      update_ms.size(), scans, wall_s, Percentile(update_ms, 0.5), Percentile(update_ms, 0.99),
      PeakRssMb());
  return 0;
}
