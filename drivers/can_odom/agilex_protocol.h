// AgileX protocol V2 as an OdometryProtocol: 0x311 → wheel odometers, 0x221 → body velocity,
// 0x211 and 0x251..0x254 decoded and kept for health/diagnostics, anything else counted.
#pragma once

#include <array>
#include <cstdint>

#include "drivers/can_odom/agilex_frames.h"
#include "drivers/can_odom/odometry_protocol.h"

namespace doa::can_odom {

struct AgilexStats {
  std::uint64_t frames = 0;
  std::uint64_t odometry_frames = 0;  // 0x311
  std::uint64_t motion_frames = 0;    // 0x221
  std::uint64_t system_frames = 0;    // 0x211
  std::uint64_t motor_frames = 0;     // 0x251..0x254
  std::uint64_t unknown_frames = 0;
  std::uint64_t malformed_frames = 0;
  // 0x211 rolling counter steps other than +1 (mod 256): lost frames or a restarted base.
  std::uint64_t rolling_counter_skips = 0;
};

class AgilexV2Protocol final : public OdometryProtocol {
 public:
  OdometryEvent Decode(const CanFrame& frame) override;
  std::span<const std::uint32_t> used_ids() const override { return kUsedIds; }
  std::string_view name() const override { return "agilex-v2"; }

  const AgilexStats& stats() const { return stats_; }
  // The latest 0x211 and per-motor feedback, for status reporting.
  bool has_system_state() const { return has_system_state_; }
  const agilex::SystemState& system_state() const { return system_state_; }
  const std::array<agilex::MotorFeedback, 4>& motor_feedback() const { return motors_; }

 private:
  static constexpr std::array<std::uint32_t, 7> kUsedIds = {agilex::kOdometryId,
                                                            agilex::kMotionStateId,
                                                            agilex::kSystemStateId,
                                                            0x251,
                                                            0x252,
                                                            0x253,
                                                            0x254};

  AgilexStats stats_;
  bool has_system_state_ = false;
  agilex::SystemState system_state_;
  std::array<agilex::MotorFeedback, 4> motors_{};
};

}  // namespace doa::can_odom
