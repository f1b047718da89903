#include "drivers/can_odom/agilex_protocol.h"

namespace doa::can_odom {

OdometryEvent AgilexV2Protocol::Decode(const CanFrame& frame) {
  ++stats_.frames;
  OdometryEvent event;
  event.stamp_ns = frame.stamp_ns;
  const bool known = !frame.extended_id &&
                     (frame.id == agilex::kOdometryId || frame.id == agilex::kMotionStateId ||
                      frame.id == agilex::kSystemStateId ||
                      (frame.id >= agilex::kFirstMotorId && frame.id <= agilex::kLastMotorId));
  if (!known) {
    ++stats_.unknown_frames;
    event.kind = OdometryEvent::Kind::kUnknownId;
    return event;
  }
  if (const auto odometers = agilex::DecodeWheelOdometers(frame)) {
    ++stats_.odometry_frames;
    event.kind = OdometryEvent::Kind::kWheelOdometers;
    event.left_mm = odometers->left_mm;
    event.right_mm = odometers->right_mm;
    return event;
  }
  if (const auto motion = agilex::DecodeMotionState(frame)) {
    ++stats_.motion_frames;
    event.kind = OdometryEvent::Kind::kBodyVelocity;
    event.linear_velocity_mps = motion->linear_velocity_mps();
    event.angular_velocity_radps = motion->angular_velocity_radps();
    return event;
  }
  if (const auto state = agilex::DecodeSystemState(frame)) {
    ++stats_.system_frames;
    if (has_system_state_ &&
        static_cast<std::uint8_t>(system_state_.rolling_counter + 1) != state->rolling_counter) {
      ++stats_.rolling_counter_skips;
    }
    system_state_ = *state;
    has_system_state_ = true;
    event.kind = OdometryEvent::Kind::kIgnored;
    return event;
  }
  if (const auto motor = agilex::DecodeMotorFeedback(frame)) {
    ++stats_.motor_frames;
    motors_[motor->motor_index] = *motor;
    event.kind = OdometryEvent::Kind::kIgnored;
    return event;
  }
  ++stats_.malformed_frames;  // a known id whose DLC is short
  event.kind = OdometryEvent::Kind::kMalformed;
  return event;
}

}  // namespace doa::can_odom
