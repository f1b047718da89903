// Per-call cost samples and their summary (min, median, max, max/median), in the unit of the
// clock that took them: guest nanoseconds, which under `qemu -icount shift=0` are executed
// aarch64 instructions (tests/board/run-budgets verifies that first).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace doa::board {

struct CallSummary {
  std::size_t calls = 0;
  std::int64_t min = 0;
  std::int64_t median = 0;
  std::int64_t max = 0;
  double max_over_median = 0.0;
};

// Samples reserved up front so that recording never allocates inside a measured loop.
class CallStats {
 public:
  explicit CallStats(std::size_t capacity) { samples_.reserve(capacity); }
  void Add(std::int64_t cost) {
    if (samples_.size() < samples_.capacity()) samples_.push_back(cost);
  }
  std::size_t size() const { return samples_.size(); }
  CallSummary Summarize() const;

 private:
  std::vector<std::int64_t> samples_;
};

// One row of the budget table.
struct BudgetRow {
  std::string what;
  CallSummary cost;
  std::int64_t target = 0;  // 0: no target (informative row); judged on the median and the max
  std::string note;
  std::int64_t max_target = 0;  // > 0: the max is judged against this instead of `target`
  std::int64_t MaxTarget() const { return max_target > 0 ? max_target : target; }
  bool Within() const { return target == 0 || (cost.median <= target && cost.max <= MaxTarget()); }
};

// Prints the table (Markdown) and one machine-readable "DOA-BOARD budget ..." line per row.
// `unit` names what the clock counts ("instructions" in the icount VM, "ns" elsewhere).
void PrintBudgetTable(const std::vector<BudgetRow>& rows, const std::string& unit);

}  // namespace doa::board
