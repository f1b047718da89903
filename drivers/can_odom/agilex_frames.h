// AgileX protocol V2 frames (Scout / Tracer / Bunker / Hunter / Ranger bases): encoders and
// decoders for the frames the daemon listens to. Facts: ../shared/protocols/agilex-can-odometry.md.
// "Motorola" byte order (big-endian), two's complement; fields keep the wire integers with the
// unit in their name, and the SI accessors convert.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "drivers/can_odom/can_frame.h"

namespace doa::can_odom::agilex {

inline constexpr std::uint32_t kSystemStateId = 0x211;  // 100 ms
inline constexpr std::uint32_t kMotionStateId = 0x221;  // 20 ms
inline constexpr std::uint32_t kOdometryId = 0x311;     // 20 ms
inline constexpr std::uint32_t kFirstMotorId = 0x251;   // 0x251..0x254, 20 ms
inline constexpr std::uint32_t kLastMotorId = 0x254;
inline constexpr std::uint8_t kFrameDlc = 8;

// 0x311: cumulative wheel odometers since power-up (not deltas: a lost frame loses no distance).
struct WheelOdometers {
  std::int32_t left_mm = 0;
  std::int32_t right_mm = 0;
  friend bool operator==(const WheelOdometers&, const WheelOdometers&) = default;
};

// 0x221: body velocities. Bytes 4..7 are reserved (base dependent) and kept raw.
struct MotionState {
  std::int16_t linear_velocity_mmps = 0;     // 0.001 m/s
  std::int16_t angular_velocity_mradps = 0;  // 0.001 rad/s
  std::uint32_t reserved = 0;                // bytes 4..7, big-endian
  double linear_velocity_mps() const { return linear_velocity_mmps * 1e-3; }
  double angular_velocity_radps() const { return angular_velocity_mradps * 1e-3; }
  friend bool operator==(const MotionState&, const MotionState&) = default;
};

// 0x211: system state. Bytes 0..4 are base-specific status bytes, kept raw.
struct SystemState {
  std::uint8_t vehicle_state = 0;              // byte 0
  std::uint8_t control_mode = 0;               // byte 1
  std::array<std::uint8_t, 3> status_bytes{};  // bytes 2..4
  std::uint16_t battery_voltage_dv = 0;        // bytes 5..6, 0.1 V
  std::uint8_t rolling_counter = 0;            // byte 7, 0..255, detects a stalled bus
  double battery_voltage_v() const { return battery_voltage_dv * 0.1; }
  friend bool operator==(const SystemState&, const SystemState&) = default;
};

// 0x251..0x254: per-motor feedback (diagnostics).
struct MotorFeedback {
  std::uint8_t motor_index = 0;  // id − 0x251, 0..3
  std::int16_t speed_rpm = 0;
  std::int16_t current_da = 0;  // 0.1 A
  std::int32_t position_pulses = 0;
  double current_a() const { return current_da * 0.1; }
  friend bool operator==(const MotorFeedback&, const MotorFeedback&) = default;
};

// Encoders: a full DLC-8 standard frame stamped with `stamp_ns`. A motor index above 3 is
// clamped to 3 (0x254).
CanFrame EncodeWheelOdometers(const WheelOdometers& odometers, std::int64_t stamp_ns);
CanFrame EncodeMotionState(const MotionState& state, std::int64_t stamp_ns);
CanFrame EncodeSystemState(const SystemState& state, std::int64_t stamp_ns);
CanFrame EncodeMotorFeedback(const MotorFeedback& feedback, std::int64_t stamp_ns);

// Decoders: nullopt when the id is not the frame's, the id is extended, or the DLC is below 8
// (a short frame is malformed, never read past its DLC).
std::optional<WheelOdometers> DecodeWheelOdometers(const CanFrame& frame);
std::optional<MotionState> DecodeMotionState(const CanFrame& frame);
std::optional<SystemState> DecodeSystemState(const CanFrame& frame);
std::optional<MotorFeedback> DecodeMotorFeedback(const CanFrame& frame);

}  // namespace doa::can_odom::agilex
