// Bytes in for McapReader: a file descriptor read through a 64 kB buffer (a recording that may
// still be growing), or a span of memory (tests, fuzzers).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "common/result.h"

namespace doa::mcap {

class ReaderInput {
 public:
  virtual ~ReaderInput() = default;
  // Up to `count` bytes; fewer only at the end of the input.
  virtual Result<std::size_t> Read(std::uint8_t* out, std::size_t count) = 0;
  // Bytes left after what was read (a file is re-measured: it may still be growing).
  virtual std::uint64_t Remaining() = 0;
};

// Takes ownership of `fd` (closed by the input); `path` names it in errors.
std::unique_ptr<ReaderInput> MakeFdInput(int fd, std::string path);
// `bytes` must outlive the input.
std::unique_ptr<ReaderInput> MakeSpanInput(std::span<const std::uint8_t> bytes);

}  // namespace doa::mcap
