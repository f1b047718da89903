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

#include "common/monotonic_clock.h"
#include "common/tum_trajectory.h"
#include "mcap/folder_to_mcap.h"
#include "sim/replay_reader.h"
#include "sim/replay_writer.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace {

using doa::sim::LoadScenario;

int Usage(std::FILE* out) {
  std::fputs(
      "usage: doa-sim run --scenario NAME|FILE --out DIR [--seed S] [--quiet] [--mcap FILE.mcap]\n"
      "       doa-sim list\n"
      "       doa-sim check --scenario NAME|FILE\n"
      "       doa-sim odometry --replay DIR --out FILE.tum\n",
      out);
  return out == stdout ? 0 : 2;
}

struct Args {
  std::string scenario;
  std::string replay;
  std::string out;
  std::string mcap;
  std::optional<std::uint64_t> seed;
  bool quiet = false;
};

bool ParseArgs(int argc, char** argv, Args& args) {
  for (int i = 0; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "doa-sim: %s needs a value\n", flag.c_str());
        return false;
      }
      out = argv[++i];
      return true;
    };
    if (flag == "--scenario") {
      if (!value(args.scenario)) return false;
    } else if (flag == "--replay") {
      if (!value(args.replay)) return false;
    } else if (flag == "--out") {
      if (!value(args.out)) return false;
    } else if (flag == "--mcap") {
      if (!value(args.mcap)) return false;
    } else if (flag == "--seed") {
      std::string text;
      if (!value(text)) return false;
      char* end = nullptr;
      const unsigned long long seed = std::strtoull(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || text[0] == '-') {
        std::fprintf(stderr, "doa-sim: --seed must be a non-negative integer, got '%s'\n",
                     text.c_str());
        return false;
      }
      args.seed = seed;
    } else if (flag == "--quiet") {
      args.quiet = true;
    } else {
      std::fprintf(stderr, "doa-sim: unknown option '%s'\n", flag.c_str());
      return false;
    }
  }
  return true;
}

int Run(const Args& args) {
  if (args.scenario.empty() || args.out.empty()) {
    std::fputs("doa-sim run: --scenario and --out are required\n", stderr);
    return 2;
  }
  auto scenario = LoadScenario(args.scenario);
  if (!scenario) {
    std::fprintf(stderr, "doa-sim: %s\n", scenario.error().message.c_str());
    return 1;
  }
  auto sim = doa::sim::Simulator::Create(*scenario, args.seed);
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
  if (args.scenario.empty()) {
    std::fputs("doa-sim check: --scenario is required\n", stderr);
    return 2;
  }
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
  if (args.replay.empty() || args.out.empty()) {
    std::fputs("doa-sim odometry: --replay and --out are required\n", stderr);
    return 2;
  }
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
  if (argc < 2) return Usage(stderr);
  const std::string command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") return Usage(stdout);
  Args args;
  if (!ParseArgs(argc - 2, argv + 2, args)) return Usage(stderr);
  if (command == "run") return Run(args);
  if (command == "list") return List();
  if (command == "check") return Check(args);
  if (command == "odometry") return Odometry(args);
  std::fprintf(stderr, "doa-sim: unknown command '%s'\n", command.c_str());
  return Usage(stderr);
}
