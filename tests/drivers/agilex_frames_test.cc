#include "drivers/can_odom/agilex_frames.h"

#include <gtest/gtest.h>

#include <array>

#include "drivers/can_odom/can_frame_source.h"

namespace doa::can_odom::agilex {
namespace {

TEST(AgilexFramesTest, WheelOdometersAreBigEndianTwosComplement) {
  const CanFrame frame = EncodeWheelOdometers({1000, -2}, 77);
  EXPECT_EQ(frame.id, 0x311U);
  EXPECT_EQ(frame.dlc, 8);
  EXPECT_EQ(frame.stamp_ns, 77);
  const std::array<std::uint8_t, 8> expected = {0x00, 0x00, 0x03, 0xE8, 0xFF, 0xFF, 0xFF, 0xFE};
  EXPECT_EQ(frame.data, expected);
  const auto decoded = DecodeWheelOdometers(frame);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(decoded->left_mm, 1000);
  EXPECT_EQ(decoded->right_mm, -2);
}

TEST(AgilexFramesTest, MotionStateRoundTripsAndConverts) {
  const MotionState state{-300, 1500, 0x01020304};
  const CanFrame frame = EncodeMotionState(state, 5);
  const std::array<std::uint8_t, 8> expected = {0xFE, 0xD4, 0x05, 0xDC, 0x01, 0x02, 0x03, 0x04};
  EXPECT_EQ(frame.id, 0x221U);
  EXPECT_EQ(frame.data, expected);
  const auto decoded = DecodeMotionState(frame);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(*decoded, state);
  EXPECT_DOUBLE_EQ(decoded->linear_velocity_mps(), -0.3);
  EXPECT_DOUBLE_EQ(decoded->angular_velocity_radps(), 1.5);
}

TEST(AgilexFramesTest, SystemStateFieldsAtDocumentedBytes) {
  SystemState state;
  state.vehicle_state = 1;
  state.control_mode = 2;
  state.status_bytes = {3, 4, 5};
  state.battery_voltage_dv = 0x0102;  // 25.8 V
  state.rolling_counter = 0xFE;
  const CanFrame frame = EncodeSystemState(state, 0);
  const std::array<std::uint8_t, 8> expected = {1, 2, 3, 4, 5, 0x01, 0x02, 0xFE};
  EXPECT_EQ(frame.id, 0x211U);
  EXPECT_EQ(frame.data, expected);
  const auto decoded = DecodeSystemState(frame);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(*decoded, state);
  EXPECT_NEAR(decoded->battery_voltage_v(), 25.8, 1e-12);
}

TEST(AgilexFramesTest, MotorFeedbackIdCarriesTheMotorIndex) {
  const MotorFeedback feedback{2, -1200, 35, -123456};
  const CanFrame frame = EncodeMotorFeedback(feedback, 0);
  EXPECT_EQ(frame.id, 0x253U);
  const auto decoded = DecodeMotorFeedback(frame);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(*decoded, feedback);
  EXPECT_NEAR(decoded->current_a(), 3.5, 1e-12);
}

TEST(AgilexFramesTest, DecodersRejectWrongIdShortAndExtendedFrames) {
  CanFrame frame = EncodeWheelOdometers({1, 2}, 0);
  EXPECT_FALSE(DecodeMotionState(frame).has_value());
  frame.dlc = 7;
  EXPECT_FALSE(DecodeWheelOdometers(frame).has_value());
  frame.dlc = 8;
  frame.extended_id = true;
  EXPECT_FALSE(DecodeWheelOdometers(frame).has_value());
  frame = EncodeMotorFeedback({0, 0, 0, 0}, 0);
  frame.id = 0x255;
  EXPECT_FALSE(DecodeMotorFeedback(frame).has_value());
}

}  // namespace
}  // namespace doa::can_odom::agilex
