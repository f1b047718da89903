// libFuzzer target: arbitrary bytes in arbitrary fragmentation through the M10P parser, scan
// assembler and backlog restamper (what the daemon's lidar thread runs). The first byte picks the
// geometry and the read sizes, each read's first byte whether it came after a stall or in a
// backlog (same stamp as the read before); invariants abort.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "drivers/m10p/backlog_restamper.h"
#include "drivers/m10p/m10p_decoder.h"

namespace {

class CheckingSink : public doa::m10p::ScanSink {
 public:
  void OnScan(const doa::LaserScan& scan) override {
    if (scan.beam_count == 0 || scan.beam_count > doa::LaserScan::kMaxBeams) std::abort();
    if (scan.first_stamp_ns > scan.last_stamp_ns + 200'000'000) std::abort();
    for (std::uint32_t i = 0; i < scan.beam_count; ++i) {
      const float angle = scan.angle_rad[i];
      if (!std::isfinite(angle) || std::abs(angle) > 3.1416F) std::abort();
      const float range = scan.range_m[i];
      if (std::isfinite(range) && (range < scan.min_range_m || range > scan.max_range_m)) {
        std::abort();
      }
    }
    // The restamper only moves stamps earlier and keeps them in order.
    if (scan.first_stamp_ns > latest_receipt_ns) std::abort();
    if (scans > 0 && scan.first_stamp_ns < previous_first_ns) std::abort();
    previous_first_ns = scan.first_stamp_ns;
    ++scans;
    beams += scan.beam_count;
  }
  std::uint64_t beams = 0;
  std::uint64_t scans = 0;
  std::int64_t previous_first_ns = 0;
  std::int64_t latest_receipt_ns = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t config = data[0];
  doa::m10p::ScanAssemblerOptions options;
  options.geometry.clockwise = (config & 1) != 0;
  options.geometry.high_reflection_mode = (config & 2) != 0;
  options.geometry.apply_device_angle_correction = (config & 4) != 0;
  options.geometry.angle_offset_deg = (config & 8) != 0 ? -90.0 : 0.0;
  options.min_beams_per_scan = (config & 16) != 0 ? 1 : 100;
  doa::m10p::M10pDecoder decoder(options);
  CheckingSink sink;
  // A small hold (1-8 revolutions, from the last byte) so backlogs overflow it too.
  doa::m10p::BacklogRestamperOptions restamper_options;
  restamper_options.max_held_scans = 1 + (data[size - 1] & 7U);
  doa::m10p::BacklogRestamper restamper(sink, restamper_options);
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  // Read sizes cycle through a pattern chosen by the config byte: 1..8 bytes, or whole.
  const std::size_t chunk = (config >> 5) == 0 ? bytes.size() + 1 : (config >> 5);
  std::int64_t stamp_ns = 0;
  for (std::size_t pos = 0; pos < bytes.size();) {
    const std::size_t n = std::min(chunk, bytes.size() - pos);
    const std::uint8_t timing = bytes[pos] & 0x0F;
    stamp_ns += timing == 0   ? 0
                : timing == 1 ? 1'500'000'000
                              : static_cast<std::int64_t>(n) * 20'000;
    sink.latest_receipt_ns = stamp_ns;
    decoder.Feed(bytes.subspan(pos, n), stamp_ns, restamper);
    if (timing == 2) restamper.ReleaseAll();  // a quiet read
    pos += n;
  }
  decoder.Flush(restamper);
  restamper.ReleaseAll();
  const auto& parser = decoder.parser().stats();
  const auto& assembler = decoder.assembler().stats();
  if (parser.bytes != bytes.size()) std::abort();
  if (decoder.parser().buffered_bytes() > doa::m10p::kMaxPacketBytes * 2) std::abort();
  if (assembler.packets != parser.data_packets) std::abort();
  if (assembler.points != sink.beams) std::abort();
  if (assembler.scans != sink.scans || restamper.held() != 0) std::abort();
  return 0;
}
