#include "daemon/record/recording_sources.h"

#include "daemon/record/recorder.h"

namespace doa::daemon {

Result<m10p::ByteRead> RecordingByteSource::Read(std::span<std::uint8_t> buffer,
                                                 std::chrono::milliseconds timeout) {
  Result<m10p::ByteRead> read = inner_->Read(buffer, timeout);
  if (read.ok() && read->status == m10p::ReadStatus::kData) {
    recorder_.RecordRead(buffer.first(read->bytes), read->stamp_ns);
  }
  return read;
}

Result<can_odom::ReadStatus> RecordingFrameSource::Next(can_odom::CanFrame& frame,
                                                        std::chrono::milliseconds timeout) {
  Result<can_odom::ReadStatus> next = inner_->Next(frame, timeout);
  if (next.ok() && *next == can_odom::ReadStatus::kFrame) recorder_.RecordFrame(frame);
  return next;
}

}  // namespace doa::daemon
