#include "daemon/command_line.h"

#include <fmt/format.h>

#include <charconv>
#include <string_view>
#include <vector>

namespace doa::daemon {

std::string Usage() {
  return fmt::format(
      "Usage: doa-slamd [--config FILE] [--out DIR] [--socket PATH] [--no-realtime]\n"
      "  or:  doa-slamd --replay DIR|FILE.mcap --out DIR [--as-fast-as-possible | --speed X] "
      "[--config "
      "FILE]\n"
      "  or:  doa-slamd --check-config FILE\n"
      "\n"
      "2D lidar SLAM daemon: M10P lidar + AgileX CAN odometry -> particle filter with the DOA\n"
      "degeneracy factor -> pose stream, status and map (daemon/README.md).\n"
      "\n"
      "  --config FILE         configuration (default {}; every key: config/doa-slamd.toml)\n"
      "  --check-config FILE   check FILE, print the first error with its line, exit 0 or 1\n"
      "  --replay DIR          play a replay folder (docs/replay-format.md) through the same\n"
      "                        parsers: m10p.bin paced by m10p.index, odom.candump; no --config\n"
      "                        needed (meta.txt gives the sensor set-up); or a recording\n"
      "                        (FILE.mcap, [record]) through the same parsers\n"
      "  --as-fast-as-possible\n"
      "                        with --replay: no pacing and no drops (deterministic)\n"
      "  --speed X             with --replay: pace at X times real time (default 1)\n"
      "  --out DIR             where map.yaml, trajectory.tum, status.log and the socket go\n"
      "                        (replaces [output] state_dir; required with --replay)\n"
      "  --socket PATH         the control socket (default [output] socket_path, or DIR/\n"
      "                        doa-slamd.sock with --out)\n"
      "  --log-level LEVEL     trace, debug, info, warn, error, off (replaces [daemon] log_level)\n"
      "  --no-realtime         ignore [realtime] (no SCHED_FIFO, pinning or mlockall)\n"
      "  --version, --help\n"
      "\n"
      "Stop with SIGTERM or SIGINT: the map and trajectory are saved and the exit code is 0.\n",
      kDefaultConfigPath);
}

Result<CommandLine> ParseCommandLine(int argc, char** argv) {
  CommandLine line;
  std::string replay;
  std::string out;
  std::string socket;
  std::string log_level;
  bool fast = false;
  bool no_realtime = false;
  double speed = 1.0;
  bool speed_given = false;
  const std::vector<std::string_view> args(argv + 1, argv + argc);
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view flag = args[i];
    const auto value = [&]() -> Result<std::string> {
      if (i + 1 >= args.size()) return Error{fmt::format("{} needs a value", flag)};
      return std::string(args[++i]);
    };
    std::string* target = nullptr;
    if (flag == "--help" || flag == "-h") {
      line.action = CommandLine::Action::kHelp;
      return line;
    } else if (flag == "--version") {
      line.action = CommandLine::Action::kVersion;
      return line;
    } else if (flag == "--config") {
      target = &line.config_path;
    } else if (flag == "--check-config") {
      line.action = CommandLine::Action::kCheckConfig;
      target = &line.config_path;
    } else if (flag == "--replay") {
      target = &replay;
    } else if (flag == "--out") {
      target = &out;
    } else if (flag == "--socket") {
      target = &socket;
    } else if (flag == "--log-level") {
      target = &log_level;
    } else if (flag == "--as-fast-as-possible") {
      fast = true;
    } else if (flag == "--no-realtime") {
      no_realtime = true;
    } else if (flag == "--speed") {
      Result<std::string> text = value();
      if (!text.ok()) return text.error();
      const auto [end, error] = std::from_chars(text->data(), text->data() + text->size(), speed);
      if (error != std::errc() || end != text->data() + text->size() || !(speed > 0.0) ||
          speed > 1000.0) {
        return Error{fmt::format("--speed must be a number in (0, 1000], got \"{}\"", *text)};
      }
      speed_given = true;
    } else {
      return Error{fmt::format("unknown argument \"{}\"", flag)};
    }
    if (target != nullptr) {
      Result<std::string> text = value();
      if (!text.ok()) return text.error();
      *target = *text;
    }
  }
  if (line.action == CommandLine::Action::kCheckConfig) return line;
  if (replay.empty() && (fast || speed_given)) {
    return Error{"--as-fast-as-possible and --speed need --replay DIR"};
  }
  if (fast && speed_given) return Error{"--as-fast-as-possible and --speed exclude each other"};
  if (!replay.empty() && out.empty()) return Error{"--replay needs --out DIR for its outputs"};

  RunOptions& run = line.run;
  if (line.config_path.empty() && replay.empty()) line.config_path = kDefaultConfigPath;
  if (!line.config_path.empty()) {
    Result<DaemonConfig> config = LoadConfig(line.config_path);
    if (!config.ok()) return config.error();
    run.config = std::move(*config);
    run.config_from_file = true;
  }
  run.replay.folder = replay;
  run.replay.as_fast_as_possible = fast;
  run.replay.speed = speed;
  run.out_dir = out;
  run.socket_path = socket;
  // A replay is not real-time critical, and a desk has no RT privileges.
  run.realtime = !no_realtime && replay.empty();
  if (!replay.empty()) run.config.output.status_log = true;
  if (!log_level.empty()) {
    static constexpr std::string_view kLevels[] = {"trace", "debug", "info",
                                                   "warn",  "error", "off"};
    bool known = false;
    for (std::string_view level : kLevels) known = known || level == log_level;
    if (!known) return Error{fmt::format("--log-level: unknown level \"{}\"", log_level)};
    run.config.log_level = log_level;
  }
  return line;
}

}  // namespace doa::daemon
