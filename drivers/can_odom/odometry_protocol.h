// The small interface between CAN frames and the wheel-odometry integrator, so another base
// (ODrive, CANopen) can be added beside AgileX: a protocol turns one frame into an event.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "drivers/can_odom/can_frame.h"

namespace doa::can_odom {

struct OdometryEvent {
  enum class Kind : std::uint8_t {
    kIgnored,         // a known frame with nothing for odometry (state, motor diagnostics)
    kWheelOdometers,  // cumulative left/right wheel distance (int32 mm, wraps)
    kBodyVelocity,    // linear/angular velocity measured by the base
    kUnknownId,       // not a frame of this protocol: counted and ignored
    kMalformed,       // a known id with a short DLC or an extended id: counted and ignored
  };
  Kind kind = Kind::kIgnored;
  std::int64_t stamp_ns = 0;
  std::int32_t left_mm = 0;             // kWheelOdometers
  std::int32_t right_mm = 0;            // kWheelOdometers
  double linear_velocity_mps = 0.0;     // kBodyVelocity
  double angular_velocity_radps = 0.0;  // kBodyVelocity
};

class OdometryProtocol {
 public:
  virtual ~OdometryProtocol() = default;
  virtual OdometryEvent Decode(const CanFrame& frame) = 0;
  // Standard ids the protocol listens to; the SocketCAN source installs kernel filters for them.
  virtual std::span<const std::uint32_t> used_ids() const = 0;
  virtual std::string_view name() const = 0;
};

}  // namespace doa::can_odom
