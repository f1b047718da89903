#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "drivers/m10p/m10p_decoder.h"
#include "drivers/m10p/m10p_index.h"
#include "tools/inspect/inspect.h"

namespace doa::inspect {
namespace {

class PrintingSink : public m10p::ScanSink {
 public:
  PrintingSink(std::ostream& out, bool print) : out_(out), print_(print) {}
  void OnScan(const LaserScan& scan) override {
    if (print_) {
      std::uint32_t valid = 0;
      float nearest_m = kNoReturnRange;
      for (std::uint32_t i = 0; i < scan.beam_count; ++i) {
        if (std::isfinite(scan.range_m[i])) {
          ++valid;
          nearest_m = std::min(nearest_m, scan.range_m[i]);
        }
      }
      char line[200];
      std::snprintf(line, sizeof line,
                    "scan %" PRIu64 " beams=%u valid=%u first_stamp_ns=%" PRId64
                    " duration_ms=%.3f nearest_m=%.3f\n",
                    index_, scan.beam_count, valid, scan.first_stamp_ns,
                    static_cast<double>(scan.last_stamp_ns - scan.first_stamp_ns) * 1e-6,
                    static_cast<double>(valid > 0 ? nearest_m : 0.0F));
      out_ << line;
    }
    ++index_;
  }
  void OnDeviceInfo(const m10p::DeviceInfoPacket& info) override {
    if (print_) out_ << "device-info angle_correction_cdeg=" << info.angle_correction_cdeg << "\n";
  }

 private:
  std::ostream& out_;
  bool print_;
  std::uint64_t index_ = 0;
};

}  // namespace

std::string FormatM10pSummary(const M10pSummary& s) {
  char line[256];
  std::snprintf(line, sizeof line,
                "scans=%" PRIu64 " points=%" PRIu64 " valid_points=%" PRIu64 " resyncs=%" PRIu64
                " bad_length=%" PRIu64 " bad_tail=%" PRIu64,
                s.scans, s.points, s.valid_points, s.resyncs, s.bad_length, s.bad_tail);
  return line;
}

Result<M10pSummary> InspectM10p(const std::string& path, const M10pInspectOptions& options,
                                std::ostream& out) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return Error{"cannot open M10P capture " + path};
  std::ostringstream contents;
  contents << file.rdbuf();
  const std::string text = contents.str();
  const std::vector<std::uint8_t> bytes(text.begin(), text.end());
  std::string index_path = options.index_path;
  if (index_path.empty() && std::filesystem::path(path).filename() == "m10p.bin") {
    const auto sibling = std::filesystem::path(path).parent_path() / "m10p.index";
    if (std::filesystem::exists(sibling)) index_path = sibling.string();
  }
  std::vector<m10p::PacketRecord> index;
  if (!index_path.empty()) {
    Result<std::vector<m10p::PacketRecord>> read = m10p::ReadM10pIndexFile(index_path);
    if (!read.ok()) return read.error();
    index = std::move(*read);
    if (!index.empty() && index.back().offset_bytes >= bytes.size()) {
      return Error{index_path + ": offsets go beyond the end of " + path};
    }
  }

  m10p::ScanAssemblerOptions assembler_options;
  assembler_options.geometry = options.geometry;
  m10p::M10pDecoder decoder(assembler_options);
  PrintingSink sink(out, options.per_scan_lines);
  const std::span<const std::uint8_t> all(bytes);
  if (!index.empty()) {
    // Each packet region with the time its last byte arrived.
    for (std::size_t i = 0; i < index.size(); ++i) {
      const std::size_t begin = i == 0 ? 0 : index[i].offset_bytes;
      const std::size_t end = i + 1 < index.size() ? index[i + 1].offset_bytes : bytes.size();
      decoder.Feed(all.subspan(begin, end - begin), index[i].stamp_ns, sink);
    }
  } else {
    // No timing: bytes arrive back to back at the link rate.
    constexpr std::size_t kChunk = 256;
    for (std::size_t begin = 0; begin < bytes.size(); begin += kChunk) {
      const std::size_t n = std::min(kChunk, bytes.size() - begin);
      decoder.Feed(all.subspan(begin, n),
                   static_cast<std::int64_t>(begin + n) * m10p::TransmissionTimeNs(1), sink);
    }
  }
  decoder.Flush(sink);
  const m10p::ParserStats& parser = decoder.parser().stats();
  const m10p::ScanAssemblerStats& assembler = decoder.assembler().stats();
  return M10pSummary{assembler.scans, assembler.points,  assembler.valid_points,
                     parser.resyncs,  parser.bad_length, parser.bad_tail};
}

}  // namespace doa::inspect
