#include "mcap/compression.h"

#include <zstd.h>

namespace doa::mcap {

const char* CompressionName(Compression compression) {
  return compression == Compression::kZstd ? "zstd" : "";
}

struct Compressor::Context {
  ZSTD_CCtx* cctx = ZSTD_createCCtx();
  ~Context() { ZSTD_freeCCtx(cctx); }
};

Compressor::Compressor(int zstd_level)
    : context_(std::make_unique<Context>()), level_(zstd_level) {}
Compressor::~Compressor() = default;

Status Compressor::Compress(std::span<const std::uint8_t> input, std::vector<std::uint8_t>& out) {
  if (context_->cctx == nullptr) return Error{"zstd: cannot create a compression context"};
  out.resize(ZSTD_compressBound(input.size()));
  const std::size_t n =
      ZSTD_compressCCtx(context_->cctx, out.data(), out.size(), input.data(), input.size(), level_);
  if (ZSTD_isError(n) != 0U) return Error{std::string("zstd: ") + ZSTD_getErrorName(n)};
  out.resize(n);
  return Status::Ok();
}

struct Decompressor::Context {
  ZSTD_DCtx* dctx = ZSTD_createDCtx();
  ~Context() { ZSTD_freeDCtx(dctx); }
};

Decompressor::Decompressor() : context_(std::make_unique<Context>()) {}
Decompressor::~Decompressor() = default;

Status Decompressor::Decompress(const std::string& compression, std::span<const std::uint8_t> input,
                                std::uint64_t uncompressed_size, std::vector<std::uint8_t>& out) {
  if (compression.empty()) {
    if (input.size() != uncompressed_size) {
      return Error{"uncompressed chunk holds " + std::to_string(input.size()) +
                   " bytes, its header says " + std::to_string(uncompressed_size)};
    }
    out.assign(input.begin(), input.end());
    return Status::Ok();
  }
  if (compression != "zstd") {
    return Error{"chunk compression \"" + compression + "\" is not supported (only zstd or none)"};
  }
  if (context_->dctx == nullptr) return Error{"zstd: cannot create a decompression context"};
  out.resize(static_cast<std::size_t>(uncompressed_size));
  const std::size_t n =
      ZSTD_decompressDCtx(context_->dctx, out.data(), out.size(), input.data(), input.size());
  if (ZSTD_isError(n) != 0U) return Error{std::string("zstd: ") + ZSTD_getErrorName(n)};
  if (n != uncompressed_size) {
    return Error{"zstd chunk decompressed to " + std::to_string(n) + " bytes, its header says " +
                 std::to_string(uncompressed_size)};
  }
  return Status::Ok();
}

}  // namespace doa::mcap
