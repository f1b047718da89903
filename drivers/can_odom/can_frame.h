// One classic CAN 2.0 frame as the drivers pass it around, stamped on receipt.
#pragma once

#include <array>
#include <cstdint>

namespace doa::can_odom {

inline constexpr std::uint32_t kMaxStandardId = 0x7FF;
inline constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFF;

struct CanFrame {
  std::int64_t stamp_ns = 0;  // CLOCK_MONOTONIC at receipt, or the log's clock in a replay
  std::uint32_t id = 0;       // 11-bit (standard) or 29-bit (extended_id) identifier, no flags
  std::uint8_t dlc = 0;       // payload bytes used, 0..8
  std::array<std::uint8_t, 8> data{};
  bool extended_id = false;

  friend bool operator==(const CanFrame&, const CanFrame&) = default;
};

}  // namespace doa::can_odom
