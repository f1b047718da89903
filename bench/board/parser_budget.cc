#include "bench/board/parser_budget.h"

#include "bench/board/instruction_clock.h"
#include "drivers/m10p/m10p_decoder.h"

namespace doa::board {
namespace {

class CountingSink final : public m10p::ScanSink {
 public:
  void OnScan(const LaserScan& scan) override {
    ++scans;
    beams += scan.beam_count;
  }
  std::uint64_t scans = 0;
  std::uint64_t beams = 0;
};

}  // namespace

BudgetRow MeasureParserPerRevolution(const ReplayLidar& lidar, std::int64_t clock_overhead) {
  CallStats stats(lidar.packets.size() / 20 + 2);
  CountingSink sink;
  m10p::M10pDecoder decoder;
  std::int64_t revolution_cost = 0;
  std::uint64_t scans_before = 0;
  const std::span<const std::uint8_t> bytes(lidar.bytes);
  for (std::size_t i = 0; i < lidar.packets.size(); ++i) {
    const std::size_t begin = lidar.packets[i].offset_bytes;
    const std::size_t end =
        i + 1 < lidar.packets.size() ? lidar.packets[i + 1].offset_bytes : lidar.bytes.size();
    const std::int64_t start = ClockNs();
    decoder.Feed(bytes.subspan(begin, end - begin), lidar.packets[i].stamp_ns, sink);
    revolution_cost += ClockNs() - start - clock_overhead;
    // A revolution's cost: every packet fed since the previous scan was delivered. The first
    // (partial, start-up) revolution is left out.
    if (sink.scans != scans_before) {
      if (scans_before > 0) stats.Add(revolution_cost);
      scans_before = sink.scans;
      revolution_cost = 0;
    }
  }
  const double beams_per_scan =
      sink.scans > 0 ? static_cast<double>(sink.beams) / static_cast<double>(sink.scans) : 0.0;
  char note[96];
  std::snprintf(note, sizeof(note), "%.0f beams/scan, %zu packets", beams_per_scan,
                lidar.packets.size());
  return BudgetRow{"M10P parser + assembler, per revolution", stats.Summarize(), 0, note};
}

}  // namespace doa::board
