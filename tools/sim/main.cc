// doa-sim: the simulator's command line.
//   doa-sim run --scenario NAME|FILE --out DIR [--seed S] [--quiet] [--mcap FILE.mcap]
//       simulates the scenario and writes a replay folder (docs/replay-format.md), and with
//       --mcap the same run as a recording (mcap/README.md); progress on
//       stderr; the last stdout line is the machine-readable summary
//       `scenario=… seed=… scans=… degenerate_scans=… duration_s=… route_length_m=…
//        lidar_packets=… can_frames=… wall_s=… realtime_ratio=… out=…`
//   doa-sim list                 the scenarios in sim/scenarios (or $DOA_SCENARIO_DIR)
//   doa-sim check --scenario X   loads and plans a scenario, prints its route length and duration
//   doa-sim odometry --replay DIR --out FILE.tum
//       the wheel odometry of a replay folder at each scan's stamp, decoded through the real
//       drivers (the "odometry only" baseline for doa-eval ate)
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/command_line.h"
#include "common/monotonic_clock.h"
#include "common/tum_trajectory.h"
#include "mcap/folder_to_mcap.h"
#include "sim/replay_reader.h"
#include "sim/replay_writer.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace {

using doa::sim::LoadScenario;

struct Args {
  std::string scenario;
  std::string replay;
  std::string out;
  std::string mcap;
  std::uint64_t seed = 0;
  bool seed_given = false;
  bool quiet = false;
};

int Run(const Args& args) {
  auto scenario = LoadScenario(args.scenario);
  if (!scenario) {
    std::fprintf(stderr, "doa-sim: %s\n", scenario.error().message.c_str());
    return 1;
  }
  auto sim = doa::sim::Simulator::Create(
      *scenario, args.seed_given ? std::optional<std::uint64_t>(args.seed) : std::nullopt);
  if (!sim) {
    std::fprintf(stderr, "doa-sim: %s\n", sim.error().message.c_str());
    return 1;
  }
  const double total_s = (*sim)->duration_s();
  const bool tty = isatty(STDERR_FILENO) != 0;
  int last_decile = -1;
  auto progress = [&](std::uint64_t scans, double sim_s) {
    if (args.quiet) return;
    const int decile = static_cast<int>(10.0 * sim_s / total_s);
    if (decile == last_decile) return;
    last_decile = decile;
    std::fprintf(stderr,
                 tty ? "\rdoa-sim: %s %3d%%  %llu scans  %.0f / %.0f s simulated"
                     : "doa-sim: %s %3d%%  %llu scans  %.0f / %.0f s simulated\n",
                 scenario->name.c_str(), decile * 10, static_cast<unsigned long long>(scans), sim_s,
                 total_s);
  };
  const std::int64_t start_ns = doa::MonotonicNowNs();
  auto summary = doa::sim::WriteReplayFolder(**sim, args.out, progress);
  const double wall_s = static_cast<double>(doa::MonotonicNowNs() - start_ns) * 1e-9;
  if (tty && !args.quiet) std::fputs("\n", stderr);
  if (!summary) {
    std::fprintf(stderr, "doa-sim: %s\n", summary.error().message.c_str());
    return 1;
  }
  if (!args.mcap.empty()) {
    auto recording = doa::mcap::ConvertReplayFolder(args.out, args.mcap);
    if (!recording) {
      std::fprintf(stderr, "doa-sim: %s\n", recording.error().message.c_str());
      return 1;
    }
  }
  std::printf(
      "scenario=%s seed=%llu scans=%llu degenerate_scans=%llu duration_s=%.3f "
      "route_length_m=%.3f lidar_packets=%llu can_frames=%llu wall_s=%.3f realtime_ratio=%.1f "
      "out=%s\n",
      scenario->name.c_str(), static_cast<unsigned long long>((*sim)->seed()),
      static_cast<unsigned long long>(summary->scans),
      static_cast<unsigned long long>(summary->degenerate_scans), summary->duration_s,
      summary->route_length_m, static_cast<unsigned long long>(summary->lidar_packets),
      static_cast<unsigned long long>(summary->can_frames), wall_s,
      wall_s > 0.0 ? summary->duration_s / wall_s : 0.0, args.out.c_str());
  return 0;
}

int List() {
  for (const std::string& name : doa::sim::ListScenarios()) {
    auto scenario = LoadScenario(name);
    std::printf("%-34s %s\n", name.c_str(),
                scenario ? scenario->description.c_str() : scenario.error().message.c_str());
  }
  return 0;
}

int Check(const Args& args) {
  auto scenario = LoadScenario(args.scenario);
  if (!scenario) {
    std::fprintf(stderr, "doa-sim: %s\n", scenario.error().message.c_str());
    return 1;
  }
  auto route = doa::sim::Route::Plan(scenario->route);
  if (!route) {
    std::fprintf(stderr, "doa-sim: %s\n", route.error().message.c_str());
    return 1;
  }
  std::printf("scenario=%s walls=%zu circles=%zu route_length_m=%.3f duration_s=%.3f\n",
              scenario->name.c_str(), scenario->world.segments.size(),
              scenario->world.circles.size(), route->length_m(), route->duration_s());
  return 0;
}

int Odometry(const Args& args) {
  auto reader = doa::sim::ReplayFolderReader::Open(args.replay);
  if (!reader) {
    std::fprintf(stderr, "doa-sim: %s\n", reader.error().message.c_str());
    return 1;
  }
  doa::Trajectory trajectory;
  auto joined = std::make_unique<doa::sim::JoinedScan>();
  for (;;) {
    auto next = (*reader)->Next(*joined);
    if (!next) {
      std::fprintf(stderr, "doa-sim: %s\n", next.error().message.c_str());
      return 1;
    }
    if (!*next) break;
    trajectory.push_back(
        {static_cast<double>(joined->scan.first_stamp_ns) * 1e-9, joined->odometry_pose});
  }
  if (doa::Status s = doa::WriteTumFile(args.out, trajectory); !s) {
    std::fprintf(stderr, "doa-sim: %s\n", s.error().message.c_str());
    return 1;
  }
  const doa::sim::ReplayReaderStats stats = (*reader)->stats();
  std::printf("poses=%zu can_frames=%llu rejected_jumps=%llu out=%s\n", trajectory.size(),
              static_cast<unsigned long long>(stats.can_frames_fed),
              static_cast<unsigned long long>(stats.odometry.rejected_jumps), args.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The simulator: scenarios into replay folders (sim/README.md).", "doa-sim"};
  app.require_subcommand(1);
  Args args;
  CLI::App* run = app.add_subcommand(
      "run",
      "Simulates the scenario into a replay folder (docs/replay-format.md); progress on stderr, "
      "the last stdout line is the machine-readable summary.");
  run->add_option("--scenario", args.scenario, "a scenario of sim/scenarios, or a file")
      ->required();
  run->add_option("--out", args.out, "the replay folder to write")->required();
  run->add_option("--seed", args.seed, "the simulator's seed (default: the scenario's own)")
      ->each([&args](const std::string&) { args.seed_given = true; });
  run->add_flag("--quiet", args.quiet, "no progress lines");
  run->add_option("--mcap", args.mcap, "also write the run as a recording (mcap/README.md)");
  CLI::App* list =
      app.add_subcommand("list", "The scenarios in sim/scenarios (or $DOA_SCENARIO_DIR).");
  CLI::App* check = app.add_subcommand(
      "check", "Loads and plans a scenario, prints its route length and duration.");
  check->add_option("--scenario", args.scenario, "a scenario of sim/scenarios, or a file")
      ->required();
  CLI::App* odometry = app.add_subcommand(
      "odometry",
      "The wheel odometry of a replay folder at each scan's stamp, decoded through the real "
      "drivers (the odometry-only baseline for doa-eval ate).");
  odometry->add_option("--replay", args.replay, "the replay folder")->required();
  odometry->add_option("--out", args.out, "the trajectory to write (TUM)")->required();
  // `doa-sim help` is `doa-sim --help`.
  std::vector<const char*> arguments(argv, argv + argc);
  if (argc == 2 && std::strcmp(argv[1], "help") == 0) arguments[1] = "--help";
  if (std::optional<int> code =
          doa::cli::Parse(app, static_cast<int>(arguments.size()), arguments.data())) {
    return *code;
  }
  return doa::cli::RunGiven({{run, [&] { return Run(args); }},
                             {list, [] { return List(); }},
                             {check, [&] { return Check(args); }},
                             {odometry, [&] { return Odometry(args); }}});
}
