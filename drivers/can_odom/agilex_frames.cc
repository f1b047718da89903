#include "drivers/can_odom/agilex_frames.h"

#include <algorithm>

namespace doa::can_odom::agilex {
namespace {

// Big-endian ("Motorola") field access; signed values are two's complement.
void PutBe16(std::uint16_t value, std::uint8_t* out) {
  out[0] = static_cast<std::uint8_t>(value >> 8);
  out[1] = static_cast<std::uint8_t>(value & 0xFF);
}
void PutBe32(std::uint32_t value, std::uint8_t* out) {
  PutBe16(static_cast<std::uint16_t>(value >> 16), out);
  PutBe16(static_cast<std::uint16_t>(value & 0xFFFF), out + 2);
}
std::uint16_t GetBe16(const std::uint8_t* in) {
  return static_cast<std::uint16_t>((in[0] << 8) | in[1]);
}
std::uint32_t GetBe32(const std::uint8_t* in) {
  return (static_cast<std::uint32_t>(GetBe16(in)) << 16) | GetBe16(in + 2);
}

CanFrame MakeFrame(std::uint32_t id, std::int64_t stamp_ns) {
  CanFrame frame;
  frame.stamp_ns = stamp_ns;
  frame.id = id;
  frame.dlc = kFrameDlc;
  return frame;
}

bool IsFullStandardFrame(const CanFrame& frame) {
  return !frame.extended_id && frame.dlc >= kFrameDlc;
}

}  // namespace

CanFrame EncodeWheelOdometers(const WheelOdometers& odometers, std::int64_t stamp_ns) {
  CanFrame frame = MakeFrame(kOdometryId, stamp_ns);
  PutBe32(static_cast<std::uint32_t>(odometers.left_mm), frame.data.data());
  PutBe32(static_cast<std::uint32_t>(odometers.right_mm), frame.data.data() + 4);
  return frame;
}

CanFrame EncodeMotionState(const MotionState& state, std::int64_t stamp_ns) {
  CanFrame frame = MakeFrame(kMotionStateId, stamp_ns);
  PutBe16(static_cast<std::uint16_t>(state.linear_velocity_mmps), frame.data.data());
  PutBe16(static_cast<std::uint16_t>(state.angular_velocity_mradps), frame.data.data() + 2);
  PutBe32(state.reserved, frame.data.data() + 4);
  return frame;
}

CanFrame EncodeSystemState(const SystemState& state, std::int64_t stamp_ns) {
  CanFrame frame = MakeFrame(kSystemStateId, stamp_ns);
  frame.data[0] = state.vehicle_state;
  frame.data[1] = state.control_mode;
  std::copy(state.status_bytes.begin(), state.status_bytes.end(), frame.data.begin() + 2);
  PutBe16(state.battery_voltage_dv, frame.data.data() + 5);
  frame.data[7] = state.rolling_counter;
  return frame;
}

CanFrame EncodeMotorFeedback(const MotorFeedback& feedback, std::int64_t stamp_ns) {
  const std::uint8_t index = std::min<std::uint8_t>(feedback.motor_index, 3);
  CanFrame frame = MakeFrame(kFirstMotorId + index, stamp_ns);
  PutBe16(static_cast<std::uint16_t>(feedback.speed_rpm), frame.data.data());
  PutBe16(static_cast<std::uint16_t>(feedback.current_da), frame.data.data() + 2);
  PutBe32(static_cast<std::uint32_t>(feedback.position_pulses), frame.data.data() + 4);
  return frame;
}

std::optional<WheelOdometers> DecodeWheelOdometers(const CanFrame& frame) {
  if (frame.id != kOdometryId || !IsFullStandardFrame(frame)) return std::nullopt;
  return WheelOdometers{static_cast<std::int32_t>(GetBe32(frame.data.data())),
                        static_cast<std::int32_t>(GetBe32(frame.data.data() + 4))};
}

std::optional<MotionState> DecodeMotionState(const CanFrame& frame) {
  if (frame.id != kMotionStateId || !IsFullStandardFrame(frame)) return std::nullopt;
  return MotionState{static_cast<std::int16_t>(GetBe16(frame.data.data())),
                     static_cast<std::int16_t>(GetBe16(frame.data.data() + 2)),
                     GetBe32(frame.data.data() + 4)};
}

std::optional<SystemState> DecodeSystemState(const CanFrame& frame) {
  if (frame.id != kSystemStateId || !IsFullStandardFrame(frame)) return std::nullopt;
  SystemState state;
  state.vehicle_state = frame.data[0];
  state.control_mode = frame.data[1];
  std::copy_n(frame.data.begin() + 2, 3, state.status_bytes.begin());
  state.battery_voltage_dv = GetBe16(frame.data.data() + 5);
  state.rolling_counter = frame.data[7];
  return state;
}

std::optional<MotorFeedback> DecodeMotorFeedback(const CanFrame& frame) {
  if (frame.id < kFirstMotorId || frame.id > kLastMotorId || !IsFullStandardFrame(frame)) {
    return std::nullopt;
  }
  return MotorFeedback{static_cast<std::uint8_t>(frame.id - kFirstMotorId),
                       static_cast<std::int16_t>(GetBe16(frame.data.data())),
                       static_cast<std::int16_t>(GetBe16(frame.data.data() + 2)),
                       static_cast<std::int32_t>(GetBe32(frame.data.data() + 4))};
}

}  // namespace doa::can_odom::agilex
