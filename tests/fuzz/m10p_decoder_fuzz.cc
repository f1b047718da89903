// libFuzzer target: arbitrary bytes in arbitrary fragmentation through the M10P parser and scan
// assembler. The first byte picks the geometry and the read sizes; invariants abort.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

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
    beams += scan.beam_count;
  }
  std::uint64_t beams = 0;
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
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  // Read sizes cycle through a pattern chosen by the config byte: 1..8 bytes, or whole.
  const std::size_t chunk = (config >> 5) == 0 ? bytes.size() + 1 : (config >> 5);
  std::int64_t stamp_ns = 0;
  for (std::size_t pos = 0; pos < bytes.size();) {
    const std::size_t n = std::min(chunk, bytes.size() - pos);
    stamp_ns += static_cast<std::int64_t>(n) * 20'000;
    decoder.Feed(bytes.subspan(pos, n), stamp_ns, sink);
    pos += n;
  }
  decoder.Flush(sink);
  const auto& parser = decoder.parser().stats();
  const auto& assembler = decoder.assembler().stats();
  if (parser.bytes != bytes.size()) std::abort();
  if (decoder.parser().buffered_bytes() > doa::m10p::kMaxPacketBytes * 2) std::abort();
  if (assembler.packets != parser.data_packets) std::abort();
  if (assembler.points != sink.beams) std::abort();
  return 0;
}
