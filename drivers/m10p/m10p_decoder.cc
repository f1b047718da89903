#include "drivers/m10p/m10p_decoder.h"

namespace doa::m10p {

void M10pDecoder::Feed(std::span<const std::uint8_t> bytes, std::int64_t stamp_ns, ScanSink& sink) {
  while (true) {
    ParseEvent event = ParseEvent::kNone;
    const std::size_t used = parser_.Parse(bytes, &event);
    bytes = bytes.subspan(used);
    if (event == ParseEvent::kDataPacket) {
      assembler_.AddPacket(parser_.data_packet(), stamp_ns, sink);
    } else if (event == ParseEvent::kDeviceInfo) {
      assembler_.SetDeviceAngleCorrection(parser_.device_info().angle_correction_cdeg);
      sink.OnDeviceInfo(parser_.device_info());
    } else {
      return;  // input exhausted
    }
  }
}

}  // namespace doa::m10p
