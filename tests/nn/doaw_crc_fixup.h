// Recomputes both CRCs of a .doaw image in place, so tests and the fuzzer can reach the checks
// that sit behind them. Test-only: a real reader must never repair a file.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "nn/weights/doaw.h"

namespace doa::nn::testing {

inline void PutLe32(std::vector<std::uint8_t>* b, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) (*b)[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

inline void PutLe64(std::vector<std::uint8_t>* b, std::size_t at, std::uint64_t v) {
  for (std::size_t i = 0; i < 8; ++i) (*b)[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

inline void FixDoawCrcs(std::vector<std::uint8_t>* b) {
  if (b->size() < kDoawHeaderBytes) return;
  std::uint64_t payload_offset = 0;
  for (std::size_t i = 0; i < 8; ++i) payload_offset |= std::uint64_t{(*b)[96 + i]} << (8 * i);
  std::uint32_t count = 0;
  for (std::size_t i = 0; i < 4; ++i) count |= std::uint32_t{(*b)[92 + i]} << (8 * i);
  const std::span<const std::uint8_t> all(*b);
  if (payload_offset <= b->size()) PutLe32(b, 112, Crc32(all.subspan(payload_offset)));
  std::vector<std::uint8_t> covered(b->begin(), b->begin() + 116);
  const std::size_t table_end = std::min<std::size_t>(
      b->size(),
      kDoawHeaderBytes + std::size_t{std::min(count, kDoawMaxTensors)} * kDoawTableEntryBytes);
  covered.insert(covered.end(), b->begin() + kDoawHeaderBytes,
                 b->begin() + static_cast<std::ptrdiff_t>(table_end));
  PutLe32(b, 116, Crc32(covered));
}

}  // namespace doa::nn::testing
