#include "bench/board/instruction_clock.h"

#include <algorithm>
#include <array>

namespace doa::board {

std::int64_t MeasureReadOverhead() {
  std::array<std::int64_t, 101> samples{};
  for (std::int64_t& sample : samples) {
    const std::int64_t a = ClockNs();
    const std::int64_t b = ClockNs();
    sample = b - a;
  }
  std::nth_element(samples.begin(), samples.begin() + 50, samples.end());
  return samples[50];
}

InstructionClockCheck CheckInstructionClock(std::int64_t iterations, int repeats) {
  InstructionClockCheck check;
  check.read_overhead = MeasureReadOverhead();
#if defined(__aarch64__)
  check.supported = true;
  check.loop_instructions = 2 * iterations;
  for (int r = 0; r < repeats; ++r) {
    auto counter = static_cast<std::uint64_t>(iterations);
    const std::int64_t start = ClockNs();
    // Exactly two instructions per iteration; the compiler cannot change an asm body.
    asm volatile(
        "1: subs %0, %0, #1\n"
        "   b.ne 1b\n"
        : "+r"(counter)
        :
        : "cc");
    const std::int64_t end = ClockNs();
    const double ratio = static_cast<double>(end - start - check.read_overhead) /
                         static_cast<double>(check.loop_instructions);
    check.ratio_min = r == 0 ? ratio : std::min(check.ratio_min, ratio);
    check.ratio_max = r == 0 ? ratio : std::max(check.ratio_max, ratio);
  }
#else
  static_cast<void>(iterations);
  static_cast<void>(repeats);
#endif
  return check;
}

}  // namespace doa::board
