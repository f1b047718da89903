#include "bench/board/filter_budget.h"

#include <cstdio>
#include <memory>

#include "bench/board/instruction_clock.h"
#include "sim/replay_reader.h"
#include "slam/filter_config_toml.h"
#include "slam/particle_filter.h"

namespace doa::board {
namespace {

// Fixed a for the measured updates: with a > 0 every particle's fused pose is scored too.
constexpr double kMeasuredFactor = 0.5;
// Issue 22: median <= 40 M instructions (every 12 Hz scan an update with a 2x margin on one core
// at IPC 1), max <= 60 M.
constexpr std::int64_t kUpdateTarget = 40'000'000;
constexpr std::int64_t kUpdateMaxTarget = 60'000'000;
// The first updates run against an almost empty map; they are cheaper and not representative.
constexpr std::size_t kWarmupUpdates = 3;

}  // namespace

Result<std::vector<BudgetRow>> MeasureFilterUpdates(const std::string& replay_dir,
                                                    const std::string& config_path,
                                                    const FilterOverrides& overrides,
                                                    std::size_t max_updates,
                                                    std::int64_t clock_overhead) {
  slam::FilterConfig filter;
  std::string settings = "FilterConfig defaults";
  if (!config_path.empty()) {
    // The [slam] tables of doa-slamd's config (the same reader doa-offline --config uses).
    if (Status status = slam::LoadFilterConfigFile(config_path, filter); !status) {
      return status.error();
    }
    settings = config_path;
  }
  filter.worker_threads = 0;
  if (overrides.linear_update_m >= 0.0) filter.linear_update_m = overrides.linear_update_m;
  if (overrides.angular_update_rad >= 0.0) filter.angular_update_rad = overrides.angular_update_rad;
  if (overrides.every_beam) filter.beams = slam::BeamSelectionConfig{};
  auto reader = sim::ReplayFolderReader::Open(replay_dir);
  if (!reader.ok()) return reader.error();
  filter.laser_mount = (*reader)->laser_mount();
  // Everything decoded up front: the measured loop does nothing but the filter.
  std::vector<sim::JoinedScan> readings;
  for (;;) {
    sim::JoinedScan joined;
    auto next = (*reader)->Next(joined);
    if (!next.ok()) return next.error();
    if (!next.value()) break;
    readings.push_back(joined);
  }
  if (readings.empty()) return Error{replay_dir + ": no scans with odometry"};

  auto created = slam::ParticleFilter::Create(filter, 42);
  if (!created.ok()) return created.error();
  slam::ParticleFilter& pf = *created.value();

  CallStats updates(max_updates);
  CallStats matching(max_updates);
  CallStats completing(max_updates);
  CallStats motion_only(readings.size());
  std::uint64_t beams = 0;
  std::uint64_t matched_beams = 0;
  std::size_t seen_updates = 0;
  for (const sim::JoinedScan& reading : readings) {
    const LaserScan& scan = reading.scan;
    const Pose2D& odom = reading.odometry_pose;
    const std::int64_t t0 = ClockNs();
    const bool triggered = pf.AddReading(scan, odom);
    const std::int64_t t1 = ClockNs();
    if (!triggered) {
      motion_only.Add(t1 - t0 - clock_overhead);
      continue;
    }
    const std::int64_t t2 = ClockNs();
    static_cast<void>(pf.CompleteUpdate(kMeasuredFactor));
    const std::int64_t t3 = ClockNs();
    if (seen_updates++ < kWarmupUpdates) continue;
    matched_beams += pf.PendingUpdate().beams_used;  // the record stays until the next reading
    matching.Add(t1 - t0 - clock_overhead);
    completing.Add(t3 - t2 - clock_overhead);
    updates.Add((t1 - t0) + (t3 - t2) - 2 * clock_overhead);
    beams += scan.beam_count;
    if (updates.size() >= max_updates) break;
  }
  if (updates.size() == 0) {
    return Error{replay_dir + ": the replay triggered no filter update after the warm-up"};
  }
  char note[256];
  std::snprintf(note, sizeof(note),
                "%d particles, %.0f beams/scan, %.0f matched (%s), a=%.1f, "
                "updates every %.2f m / %.2f rad, %s",
                filter.particles, static_cast<double>(beams) / static_cast<double>(updates.size()),
                static_cast<double>(matched_beams) / static_cast<double>(updates.size()),
                overrides.every_beam ? "every beam" : "beam selection", kMeasuredFactor,
                filter.linear_update_m, filter.angular_update_rad, settings.c_str());
  std::vector<BudgetRow> rows;
  rows.push_back({"filter update (AddReading + CompleteUpdate)", updates.Summarize(), kUpdateTarget,
                  note, kUpdateMaxTarget});
  rows.push_back({"  of which scan matching (AddReading)", matching.Summarize(), 0, ""});
  rows.push_back({"  of which fusion, weights, resampling, map (CompleteUpdate)",
                  completing.Summarize(), 0, ""});
  rows.push_back({"reading without update (motion model only)", motion_only.Summarize(), 0, ""});
  return rows;
}

}  // namespace doa::board
