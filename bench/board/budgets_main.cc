// doa-board-budgets: the per-call cost of the real-time pieces on the robot's CPU, measured in
// the emulated Cortex-A72 with `-icount shift=0`, where the guest clock counts executed
// instructions (tests/board/run-budgets boots it; `make board-budgets`). It first checks that the
// clock really counts instructions (a loop of known length), then reports per call:
//   DOA inference, float and fixed point (min, median, max over --calls inputs),
//   one filter update with 30 particles on the replay's 1667-beam M10P scans (median, max),
//   the M10P parser + assembler per revolution,
// as a Markdown table with the targets and the estimated time on a 1.5 GHz A72.
// Natively (no icount) the same binary reports nanoseconds of this machine instead.
//
// Usage: doa-board-budgets --replay DIR [--weights FILE.doaw] [--calls N] [--updates N]
//                          [--unit instructions|ns] [--config doa-slamd.toml]
//                          [--linear-update-m X] [--angular-update-rad X]
//                          [--beams config|every]   (every: GMapping's every beam, to compare)
#include <charconv>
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

// A whole-string number, or nullopt (so "--calls 2x" is an error, not 2).
template <class T>
std::optional<T> ParseNumber(const std::string& text) {
  T value{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size()) return std::nullopt;
  return value;
}

int Usage(const char* why) {
  std::fprintf(stderr,
               "doa-board-budgets: %s\nusage: doa-board-budgets --replay DIR [--weights FILE] "
               "[--calls N] [--updates N] [--unit instructions|ns] [--config FILE] "
               "[--linear-update-m X] [--angular-update-rad X] [--beams config|every]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace doa;
  Args args;
  for (int i = 1; i < argc; i += 2) {
    const std::string key = argv[i];
    if (i + 1 >= argc) return Usage(("missing value for " + key).c_str());
    const std::string value = argv[i + 1];
    if (key == "--replay") {
      args.replay_dir = value;
    } else if (key == "--weights") {
      args.weights_path = value;
    } else if (key == "--config") {
      args.config_path = value;
    } else if (key == "--unit" && (value == "instructions" || value == "ns")) {
      args.unit = value;
    } else if (key == "--calls" || key == "--updates") {
      const auto n = ParseNumber<std::size_t>(value);
      if (!n || *n == 0) return Usage((key + " needs a positive integer, got " + value).c_str());
      (key == "--calls" ? args.calls : args.updates) = *n;
    } else if (key == "--linear-update-m" || key == "--angular-update-rad") {
      const auto x = ParseNumber<double>(value);
      if (!x || *x < 0) return Usage((key + " needs a number >= 0, got " + value).c_str());
      (key == "--linear-update-m" ? args.overrides.linear_update_m
                                  : args.overrides.angular_update_rad) = *x;
    } else if (key == "--beams" && (value == "config" || value == "every")) {
      args.overrides.every_beam = value == "every";
    } else {
      return Usage(("unknown argument " + key + " " + value).c_str());
    }
  }
  if (args.replay_dir.empty()) return Usage("--replay DIR is required");
  if (args.calls < 10) return Usage("--calls must be at least 10");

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
    std::printf("DOA-BOARD budgets result=fail error=\"instruction counting needs aarch64\"\n");
    return 1;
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
    if (!loaded.ok()) {
      std::printf("DOA-BOARD budgets result=fail error=\"%s\"\n", loaded.error().message.c_str());
      return 1;
    }
    weights = std::move(loaded.value());
    weights_note = args.weights_path;
  } else {
    weights = board::MakeRandomWeights(inputs, prng);
  }
  std::string error;
  for (board::BudgetRow& row : board::MeasureInference(*weights, inputs, overhead, &error)) {
    rows.push_back(std::move(row));
  }
  if (!error.empty()) {
    std::printf("DOA-BOARD budgets result=fail error=\"%s\"\n", error.c_str());
    return 1;
  }

  // 3. Filter updates and 4. the parser, on the replay's real byte stream.
  auto lidar = board::LoadReplayLidar(args.replay_dir);
  if (!lidar.ok()) {
    std::printf("DOA-BOARD budgets result=fail error=\"%s\"\n", lidar.error().message.c_str());
    return 1;
  }
  auto filter_rows = board::MeasureFilterUpdates(args.replay_dir, args.config_path, args.overrides,
                                                 args.updates, overhead);
  if (!filter_rows.ok()) {
    std::printf("DOA-BOARD budgets result=fail error=\"%s\"\n",
                filter_rows.error().message.c_str());
    return 1;
  }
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
