#include "bench/board/call_stats.h"

#include <algorithm>
#include <cstdio>

namespace doa::board {

CallSummary CallStats::Summarize() const {
  CallSummary summary;
  summary.calls = samples_.size();
  if (samples_.empty()) return summary;
  std::vector<std::int64_t> sorted = samples_;
  std::sort(sorted.begin(), sorted.end());
  summary.min = sorted.front();
  summary.max = sorted.back();
  // Lower median for even counts: a value that was actually measured.
  summary.median = sorted[(sorted.size() - 1) / 2];
  summary.max_over_median =
      summary.median > 0 ? static_cast<double>(summary.max) / static_cast<double>(summary.median)
                         : 0.0;
  return summary;
}

namespace {

// 1234567 -> "1.235 M"; small counts stay exact.
std::string Human(std::int64_t n) {
  char text[32];
  if (n >= 1'000'000) {
    std::snprintf(text, sizeof(text), "%.3f M", static_cast<double>(n) * 1e-6);
  } else if (n >= 10'000) {
    std::snprintf(text, sizeof(text), "%.1f k", static_cast<double>(n) * 1e-3);
  } else {
    std::snprintf(text, sizeof(text), "%lld", static_cast<long long>(n));
  }
  return text;
}

}  // namespace

void PrintBudgetTable(const std::vector<BudgetRow>& rows, const std::string& unit) {
  const bool instructions = unit == "instructions";
  std::printf("| per call (%s) | calls | min | median | max | max/median | target | %s |\n",
              unit.c_str(), instructions ? "A72 @ 1.5 GHz, 1-2 IPC (N/1.5 .. N/3 ns)" : "-");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const BudgetRow& row : rows) {
    const CallSummary& c = row.cost;
    // Targets are instruction counts: judged only when the clock counts instructions.
    std::string target = row.target > 0 ? "<= " + Human(row.target) : "-";
    if (row.max_target > 0) target += ", max <= " + Human(row.max_target);
    if (row.target > 0 && instructions) {
      target += c.median <= row.target ? ": median ok" : ": median OVER";
      target += c.max <= row.MaxTarget() ? ", max ok" : ", max OVER";
    }
    char estimate[96] = "-";
    if (instructions) {
      // A72 at 1.5 GHz retires about 1-2 instructions per cycle (design doc): N/1.5 .. N/3 ns.
      std::snprintf(estimate, sizeof(estimate), "%.3f .. %.3f ms (max)",
                    static_cast<double>(c.max) / 3.0 * 1e-6,
                    static_cast<double>(c.max) / 1.5 * 1e-6);
    }
    std::printf("| %s | %zu | %s | %s | %s | %.2f | %s | %s |\n", row.what.c_str(), c.calls,
                Human(c.min).c_str(), Human(c.median).c_str(), Human(c.max).c_str(),
                c.max_over_median, target.c_str(), estimate);
  }
  for (const BudgetRow& row : rows) {
    const CallSummary& c = row.cost;
    std::printf(
        "DOA-BOARD budget what=\"%s\" unit=%s calls=%zu min=%lld median=%lld max=%lld "
        "max_over_median=%.3f target=%lld max_target=%lld within=%s note=\"%s\"\n",
        row.what.c_str(), unit.c_str(), c.calls, static_cast<long long>(c.min),
        static_cast<long long>(c.median), static_cast<long long>(c.max), c.max_over_median,
        static_cast<long long>(row.target), static_cast<long long>(row.MaxTarget()),
        row.target == 0 || !instructions ? "n/a" : (row.Within() ? "yes" : "no"), row.note.c_str());
  }
}

}  // namespace doa::board
