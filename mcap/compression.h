// Chunk compression: zstd (libzstd) or none. Contexts are kept between calls.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/result.h"
#include "mcap/mcap_format.h"

namespace doa::mcap {

class Compressor {
 public:
  explicit Compressor(int zstd_level = 3);
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;
  // Replaces `out` with the zstd frame of `input`.
  Status Compress(std::span<const std::uint8_t> input, std::vector<std::uint8_t>& out);

 private:
  struct Context;
  std::unique_ptr<Context> context_;
  int level_;
};

class Decompressor {
 public:
  Decompressor();
  ~Decompressor();
  Decompressor(const Decompressor&) = delete;
  Decompressor& operator=(const Decompressor&) = delete;
  // `compression` is the chunk's field; `out` gets exactly `uncompressed_size` bytes or an error
  // says why (unknown algorithm, corrupt frame, size mismatch).
  Status Decompress(const std::string& compression, std::span<const std::uint8_t> input,
                    std::uint64_t uncompressed_size, std::vector<std::uint8_t>& out);

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

}  // namespace doa::mcap
