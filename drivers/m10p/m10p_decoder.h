// The M10P receive path in one object: bytes (any fragmentation, stamped on receipt) →
// parser → scan assembler → ScanSink. What the daemon's lidar thread, the simulator's
// in-process stream and doa-inspect run. No allocation, no logging.
#pragma once

#include <cstdint>
#include <span>

#include "drivers/m10p/m10p_parser.h"
#include "drivers/m10p/scan_assembler.h"

namespace doa::m10p {

class M10pDecoder {
 public:
  explicit M10pDecoder(const ScanAssemblerOptions& options = {}) : assembler_(options) {}

  // Feeds bytes whose last one arrived at `stamp_ns` (ByteRead::stamp_ns). Every packet that
  // completes inside `bytes` is stamped `stamp_ns`, which is exact when each read ends at a
  // packet boundary (the replay source) and an upper bound otherwise. A device-information
  // packet updates the assembler's angle correction and is passed to the sink.
  void Feed(std::span<const std::uint8_t> bytes, std::int64_t stamp_ns, ScanSink& sink);
  // End of stream: delivers the scan in progress if it is long enough.
  void Flush(ScanSink& sink) { assembler_.Flush(sink); }
  // After a reconnect: drop partial packet and scan, keep counters.
  void Reset() {
    parser_.Reset();
    assembler_.Reset();
  }

  const M10pParser& parser() const { return parser_; }
  const ScanAssembler& assembler() const { return assembler_; }

 private:
  M10pParser parser_;
  ScanAssembler assembler_;
};

}  // namespace doa::m10p
