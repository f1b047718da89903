// The clock the budgets are measured with. Under `qemu-system-aarch64 -icount shift=0` the
// guest's CLOCK_MONOTONIC advances exactly 1 ns per executed instruction, so a difference of two
// readings is an instruction count (plus the kernel's tick handler when a tick falls inside,
// about 0.1 %). CheckInstructionClock proves that on the running machine with a loop of known
// length before anything is reported as "instructions".
#pragma once

#include <time.h>

#include <cstdint>

namespace doa::board {

inline std::int64_t ClockNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct InstructionClockCheck {
  bool supported = false;  // false off aarch64: the loop's instruction count is only known there
  std::int64_t loop_instructions = 0;
  // measured / loop_instructions over the repeats, clock overhead removed: 1.000 under icount
  // shift=0. The minimum is the tick-free run; the maximum shows what a kernel tick adds.
  double ratio_min = 0.0;
  double ratio_max = 0.0;
  std::int64_t read_overhead = 0;  // median cost of one back-to-back pair of ClockNs() calls
};

// Runs a `subs; b.ne` loop (2 instructions per iteration) of `iterations`, `repeats` times, and
// compares each clock difference with 2 · iterations.
InstructionClockCheck CheckInstructionClock(std::int64_t iterations, int repeats);

// Median cost of reading the clock twice in a row: subtracted from every sample.
std::int64_t MeasureReadOverhead();

}  // namespace doa::board
