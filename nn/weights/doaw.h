// The .doaw weights file: a little-endian container of named tensors with a fixed header, a
// tensor table and CRC-32 checks (layout in nn/README.md, "The .doaw format"). This layer knows
// nothing about the network; nn/weights/network_file.h maps the DOA network onto it.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/result.h"

namespace doa::nn {

inline constexpr std::array<char, 4> kDoawMagic = {'D', 'O', 'A', 'W'};
inline constexpr std::uint32_t kDoawVersion = 1;
inline constexpr std::uint32_t kDoawHeaderBytes = 128;
inline constexpr std::uint32_t kDoawTableEntryBytes = 80;
inline constexpr std::uint32_t kDoawAlignment = 64;  // every tensor starts on a 64-byte boundary
inline constexpr std::uint32_t kDoawMaxTensors = 1024;
inline constexpr std::uint32_t kDoawMaxActivationScales = 16;
inline constexpr std::uint32_t kDoawMaxRank = 4;
inline constexpr std::size_t kDoawMaxNameBytes = 47;  // 48-byte field, NUL-terminated

enum class DType : std::uint32_t { kF32 = 1, kF16 = 2, kI8 = 3, kI32 = 4 };
std::size_t DTypeBytes(DType dtype);
const char* DTypeName(DType dtype);

struct DoawHeader {
  std::uint32_t version = kDoawVersion;
  std::uint32_t architecture_id = 0;
  std::uint32_t normalization_id = 0;
  float input_scale_per_m = 0.0F;
  std::vector<float> activation_scales;  // at most kDoawMaxActivationScales
};

struct DoawTensor {
  std::string name;
  DType dtype = DType::kF32;
  std::vector<std::uint32_t> shape;  // 1..kDoawMaxRank dimensions, each >= 1
  std::vector<std::uint8_t> data;    // little-endian elements, size = product(shape) × dtype bytes
};

struct DoawFile {
  DoawHeader header;
  std::vector<DoawTensor> tensors;

  const DoawTensor* Find(const std::string& name) const;
};

// Serialises with offsets, padding and both CRCs filled in. Checks what the reader checks and
// returns an error naming the field if `file` could not be read back.
Result<std::vector<std::uint8_t>> SerializeDoaw(const DoawFile& file);

// Parses and validates a whole file image; every rejection names the offending field.
Result<DoawFile> ParseDoaw(std::span<const std::uint8_t> bytes);

// Files larger than kMaxDoawFileBytes are refused before anything is allocated.
inline constexpr std::uint64_t kMaxDoawFileBytes = 64ULL << 20;
Result<DoawFile> ReadDoawFile(const std::string& path);
Status WriteDoawFile(const std::string& path, const DoawFile& file);

// CRC-32 (IEEE 802.3, zlib's crc32) of a byte range.
std::uint32_t Crc32(std::span<const std::uint8_t> bytes);

}  // namespace doa::nn
