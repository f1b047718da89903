// CRC-32 (ISO-HDLC, zlib's crc32: what MCAP's CRC fields hold), updated incrementally.
#pragma once

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <span>

namespace doa::mcap {

class Crc32 {
 public:
  void Update(std::span<const std::uint8_t> bytes) {
    while (!bytes.empty()) {
      const std::size_t piece = std::min<std::size_t>(bytes.size(), 1U << 30);
      value_ = ::crc32(value_, bytes.data(), static_cast<uInt>(piece));
      bytes = bytes.subspan(piece);
    }
  }
  std::uint32_t value() const { return static_cast<std::uint32_t>(value_); }

 private:
  uLong value_ = ::crc32(0L, Z_NULL, 0);
};

inline std::uint32_t Crc32Of(std::span<const std::uint8_t> bytes) {
  Crc32 crc;
  crc.Update(bytes);
  return crc.value();
}

}  // namespace doa::mcap
