#include "daemon/command_line.h"

#include <fmt/format.h>

#include <limits>

#include "common/command_line.h"

namespace doa::daemon {

std::optional<int> ParseCommandLine(int argc, char** argv, CommandLine& line) {
  CLI::App app{
      "2D lidar SLAM daemon: M10P lidar + AgileX CAN odometry -> particle filter with "
      "the DOA degeneracy factor -> pose stream, status and map (daemon/README.md).",
      "doa-slamd"};
  cli::SetUsage(app, {"doa-slamd [--config FILE] [--out DIR] [--socket PATH] [--no-realtime]",
                      "doa-slamd --replay DIR|FILE.mcap --out DIR [--as-fast-as-possible | "
                      "--speed X] [--config FILE]",
                      "doa-slamd --check-config FILE"});
  app.footer(
      "Stop with SIGTERM or SIGINT: the map and trajectory are saved and the exit code "
      "is 0.");
  ReplayOptions& replay = line.run.replay;
  app.add_option("--config", line.config_path,
                 fmt::format("configuration (default {}; every key: config/doa-slamd.toml)",
                             kDefaultConfigPath))
      ->type_name("FILE");
  std::string check_config;
  CLI::Option* check =
      app.add_option("--check-config", check_config,
                     "check FILE, print the first error with its line, exit 0 or 1")
          ->type_name("FILE");
  app.add_option("--replay", replay.folder,
                 "play a replay folder (docs/replay-format.md) through the same parsers: "
                 "m10p.bin paced by m10p.index, odom.candump; no --config needed (meta.txt "
                 "gives the sensor set-up); or a recording (FILE.mcap, [record]) through the "
                 "same parsers")
      ->type_name("DIR");
  CLI::Option* fast = app.add_flag("--as-fast-as-possible", replay.as_fast_as_possible,
                                   "with --replay: no pacing and no drops (deterministic)");
  CLI::Option* speed =
      app.add_option("--speed", replay.speed, "with --replay: pace at X times real time")
          ->capture_default_str()
          ->check(CLI::Range(std::numeric_limits<double>::min(), 1000.0));
  fast->excludes(speed);
  app.add_option("--out", line.run.out_dir,
                 "where map.yaml, trajectory.tum, status.log and the socket go (replaces "
                 "[output] state_dir; required with --replay)")
      ->type_name("DIR");
  app.add_option("--socket", line.run.socket_path,
                 "the control socket (default [output] socket_path, or DIR/doa-slamd.sock with "
                 "--out)")
      ->type_name("PATH");
  app.add_option("--log-level", line.log_level, "replaces [daemon] log_level")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  bool no_realtime = false;
  app.add_flag("--no-realtime", no_realtime,
               "ignore [realtime] (no SCHED_FIFO, pinning or mlockall)");
  bool version = false;
  app.add_flag("--version", version, "print the version and exit");
  if (std::optional<int> code = cli::Parse(app, argc, argv)) return code;

  if (version) {
    line.action = CommandLine::Action::kVersion;
    return std::nullopt;
  }
  if (check->count() > 0) {
    line.action = CommandLine::Action::kCheckConfig;
    line.config_path = check_config;
    return std::nullopt;
  }
  if (replay.folder.empty() && (fast->count() > 0 || speed->count() > 0)) {
    return cli::UsageError(app, "--as-fast-as-possible and --speed need --replay DIR");
  }
  if (!replay.folder.empty() && line.run.out_dir.empty()) {
    return cli::UsageError(app, "--replay needs --out DIR for its outputs");
  }
  // A replay is not real-time critical, and a desk has no RT privileges.
  line.run.realtime = !no_realtime && replay.folder.empty();
  return std::nullopt;
}

Status LoadRunConfig(CommandLine& line) {
  RunOptions& run = line.run;
  if (line.config_path.empty() && run.replay.folder.empty()) line.config_path = kDefaultConfigPath;
  if (!line.config_path.empty()) {
    Result<DaemonConfig> config = LoadConfig(line.config_path);
    if (!config.ok()) return config.error();
    run.config = std::move(*config);
    run.config_from_file = true;
  }
  if (!run.replay.folder.empty()) run.config.output.status_log = true;
  if (!line.log_level.empty()) run.config.log_level = line.log_level;
  return Status::Ok();
}

}  // namespace doa::daemon
