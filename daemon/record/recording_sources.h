// The recorder's taps on the daemon's inputs: a ByteSource and a CanFrameSource that wrap the
// real ones, pass every read and frame on unchanged (same bytes, same stamp) and push a copy
// into the recorder's drop-newest rings. The readers do not know they are recorded.
#pragma once

#include <memory>

#include "drivers/can_odom/can_frame_source.h"
#include "drivers/m10p/byte_source.h"

namespace doa::daemon {

class Recorder;

class RecordingByteSource final : public m10p::ByteSource {
 public:
  RecordingByteSource(std::unique_ptr<m10p::ByteSource> inner, Recorder& recorder)
      : inner_(std::move(inner)), recorder_(recorder) {}
  Result<m10p::ByteRead> Read(std::span<std::uint8_t> buffer,
                              std::chrono::milliseconds timeout) override;
  void RequestShutdown() override { inner_->RequestShutdown(); }
  Status Write(std::span<const std::uint8_t> bytes) override { return inner_->Write(bytes); }
  std::string Describe() const override { return inner_->Describe(); }

 private:
  std::unique_ptr<m10p::ByteSource> inner_;
  Recorder& recorder_;
};

class RecordingFrameSource final : public can_odom::CanFrameSource {
 public:
  RecordingFrameSource(std::unique_ptr<can_odom::CanFrameSource> inner, Recorder& recorder)
      : inner_(std::move(inner)), recorder_(recorder) {}
  Result<can_odom::ReadStatus> Next(can_odom::CanFrame& frame,
                                    std::chrono::milliseconds timeout) override;
  void RequestShutdown() override { inner_->RequestShutdown(); }
  can_odom::FrameSourceStats stats() const override { return inner_->stats(); }
  std::string Describe() const override { return inner_->Describe(); }

 private:
  std::unique_ptr<can_odom::CanFrameSource> inner_;
  Recorder& recorder_;
};

}  // namespace doa::daemon
