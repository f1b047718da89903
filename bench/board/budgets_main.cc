// doa-board-budgets: the per-call cost of the real-time pieces on the robot's CPU, measured in
// the emulated Cortex-A72 with `-icount shift=0`, where the guest clock counts executed
// instructions (tests/board/run-budgets boots it; `make board-budgets`). It first checks that the
// clock really counts instructions (a loop of known length), then reports per call:
//   DOA inference, float and fixed point (min, median, max over --calls inputs),
//   one filter update with 30 particles on the replay's 1667-beam M10P scans (median, max),
//   the M10P parser + assembler per revolution,
// as a Markdown table with the targets and the estimated time on a 1.5 GHz A72.
// Natively (no icount) the same binary reports nanoseconds of this machine instead.
// `doa-board-budgets --help` lists the options.
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "bench/board/call_stats.h"
#include "bench/board/filter_budget.h"
#include "bench/board/inference_budget.h"
#include "bench/board/instruction_clock.h"
#include "bench/board/parser_budget.h"
#include "bench/board/replay_input.h"
#include "common/command_line.h"
#include "nn/engine/normalize.h"
#include "nn/weights/network_file.h"

namespace {

struct Args {
  std::string replay_dir;
  std::string weights_path;
  std::string config_path;
  std::string unit = "ns";
  std::size_t calls = 200;
  std::size_t updates = 20;
  doa::board::FilterOverrides overrides;
};

// A failure of the tool itself (the guest harness reads this line).
int Fail(const std::string& error) {
  std::printf("DOA-BOARD budgets result=fail error=\"%s\"\n", error.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace doa;
  Args args;
  CLI::App app{
      "The per-call cost of the real-time pieces (DOA inference, one filter update, the "
      "M10P parser) on the robot's CPU: instructions in the emulated Cortex-A72 under "
      "qemu -icount shift=0, or ns of this machine natively (tests/board/README.md).",
      "doa-board-budgets"};
  app.add_option("--replay", args.replay_dir, "a replay folder (docs/replay-format.md)")
      ->required();
  app.add_option("--weights", args.weights_path, "the network's .doaw (default: random weights)");
  app.add_option("--calls", args.calls, "inference inputs measured (at least 10)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--updates", args.updates, "filter updates measured")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--unit", args.unit, "instructions (under -icount) or ns")
      ->capture_default_str()
      ->check(CLI::IsMember({"instructions", "ns"}));
  app.add_option("--config", args.config_path,
                 "doa-slamd's TOML: the [slam] tables the robot runs (default: FilterConfig's)");
  app.add_option("--linear-update-m", args.overrides.linear_update_m,
                 "the filter's linear update threshold, m (default: the configuration's)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--angular-update-rad", args.overrides.angular_update_rad,
                 "the filter's angular update threshold, rad (default: the configuration's)")
      ->check(CLI::NonNegativeNumber);
  std::string beams = "config";
  app.add_option("--beams", beams, "config: the configuration's beam selection; every: GMapping's")
      ->capture_default_str()
      ->check(CLI::IsMember({"config", "every"}));
  if (std::optional<int> code = cli::Parse(app, argc, argv)) return *code;
  if (args.calls < 10) return cli::UsageError(app, "--calls must be at least 10");
  args.overrides.every_beam = beams == "every";

  // 1. Is the clock an instruction counter? Only then are the numbers instructions.
  const board::InstructionClockCheck check = board::CheckInstructionClock(1'000'000, 9);
  if (check.supported) {
    std::printf(
        "DOA-BOARD icount-check loop_instructions=%lld ratio_min=%.5f ratio_max=%.5f "
        "clock_read_overhead=%lld\n",
        static_cast<long long>(check.loop_instructions), check.ratio_min, check.ratio_max,
        static_cast<long long>(check.read_overhead));
    // The tick-free run must be exact to the clock's 16-instruction resolution (0.1 %).
    if (args.unit == "instructions" && (check.ratio_min < 0.999 || check.ratio_min > 1.001)) {
      std::printf(
          "DOA-BOARD budgets result=fail error=\"the clock does not count instructions (loop "
          "ratio %.4f): run under qemu -icount shift=0\"\n",
          check.ratio_min);
      return 1;
    }
  } else if (args.unit == "instructions") {
    return Fail("instruction counting needs aarch64");
  }
  const std::int64_t overhead = check.read_overhead;
  std::vector<board::BudgetRow> rows;

  // 2. DOA inference.
  std::mt19937 prng(42);
  const std::vector<nn::TokenPair> inputs =
      board::MakeInferenceInputs(args.calls, nn::kDefaultInputScalePerM, prng);
  std::unique_ptr<nn::NetworkWeights> weights;
  std::string weights_note = "random weights (seed 42)";
  if (!args.weights_path.empty()) {
    auto loaded = nn::ReadNetworkFile(args.weights_path);
    if (!loaded.ok()) return Fail(loaded.error().message);
    weights = std::move(loaded.value());
    weights_note = args.weights_path;
  } else {
    weights = board::MakeRandomWeights(inputs, prng);
  }
  std::string error;
  for (board::BudgetRow& row : board::MeasureInference(*weights, inputs, overhead, &error)) {
    rows.push_back(std::move(row));
  }
  if (!error.empty()) return Fail(error);

  // 3. Filter updates and 4. the parser, on the replay's real byte stream.
  auto lidar = board::LoadReplayLidar(args.replay_dir);
  if (!lidar.ok()) return Fail(lidar.error().message);
  auto filter_rows = board::MeasureFilterUpdates(args.replay_dir, args.config_path, args.overrides,
                                                 args.updates, overhead);
  if (!filter_rows.ok()) return Fail(filter_rows.error().message);
  for (board::BudgetRow& row : filter_rows.value()) rows.push_back(std::move(row));
  rows.push_back(board::MeasureParserPerRevolution(*lidar, overhead));

  std::printf("\nweights: %s; clock read overhead %lld subtracted from every sample\n\n",
              weights_note.c_str(), static_cast<long long>(overhead));
  board::PrintBudgetTable(rows, args.unit);
  // "over": some row's max exceeds its instruction target (reported, not an error of the tool).
  bool within = true;
  for (const board::BudgetRow& row : rows) {
    if (!row.Within()) within = false;
  }
  const char* verdict = args.unit != "instructions" ? "measured" : (within ? "pass" : "over");
  std::printf("DOA-BOARD budgets result=%s unit=%s rows=%zu\n", verdict, args.unit.c_str(),
              rows.size());
  return 0;
}
