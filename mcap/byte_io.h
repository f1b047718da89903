// Little-endian serialisation of MCAP's field types: ByteWriter appends to a vector, ByteReader
// walks a span and turns every overrun into a failed read (never reads past the end).
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mcap/mcap_format.h"

namespace doa::mcap {

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(out) {}

  void U8(std::uint8_t value) { out_.push_back(value); }
  void U16(std::uint16_t value) { Little(value, 2); }
  void U32(std::uint32_t value) { Little(value, 4); }
  void U64(std::uint64_t value) { Little(value, 8); }
  void Raw(std::span<const std::uint8_t> bytes) {
    out_.insert(out_.end(), bytes.begin(), bytes.end());
  }
  void Raw(std::string_view bytes) {
    const auto* first = reinterpret_cast<const std::uint8_t*>(bytes.data());
    out_.insert(out_.end(), first, first + bytes.size());
  }
  // String and uint32-length-prefixed Bytes share one layout.
  void String(std::string_view text) {
    U32(static_cast<std::uint32_t>(text.size()));
    Raw(text);
  }
  void Map(const StringMap& map) {
    std::size_t bytes = 0;
    for (const auto& [key, value] : map) bytes += 8 + key.size() + value.size();
    U32(static_cast<std::uint32_t>(bytes));
    for (const auto& [key, value] : map) {
      String(key);
      String(value);
    }
  }
  // Starts a record; FinishRecord(start) fills in its content length.
  std::size_t BeginRecord(Opcode opcode) {
    const std::size_t start = out_.size();
    U8(static_cast<std::uint8_t>(opcode));
    U64(0);
    return start;
  }
  void FinishRecord(std::size_t start) {
    const std::uint64_t length = out_.size() - start - kRecordPrefixBytes;
    for (int i = 0; i < 8; ++i) {
      out_[start + 1 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(length >> (8 * i));
    }
  }

 private:
  void Little(std::uint64_t value, int bytes) {
    for (int i = 0; i < bytes; ++i) out_.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
  }
  std::vector<std::uint8_t>& out_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}

  bool U8(std::uint8_t& value) { return Little(value, 1); }
  bool U16(std::uint16_t& value) { return Little(value, 2); }
  bool U32(std::uint32_t& value) { return Little(value, 4); }
  bool U64(std::uint64_t& value) { return Little(value, 8); }
  bool Span(std::size_t count, std::span<const std::uint8_t>& out) {
    if (count > remaining()) return false;
    out = bytes_.subspan(position_, count);
    position_ += count;
    return true;
  }
  bool String(std::string& out) {
    std::uint32_t length = 0;
    std::span<const std::uint8_t> text;
    if (!U32(length) || !Span(length, text)) return false;
    out.assign(reinterpret_cast<const char*>(text.data()), text.size());
    return true;
  }
  bool Map(StringMap& out) {
    std::uint32_t bytes = 0;
    std::span<const std::uint8_t> body;
    if (!U32(bytes) || !Span(bytes, body)) return false;
    ByteReader entries(body);
    while (entries.remaining() > 0) {
      std::string key;
      std::string value;
      if (!entries.String(key) || !entries.String(value)) return false;
      out[key] = std::move(value);
    }
    return true;
  }
  std::size_t remaining() const { return bytes_.size() - position_; }
  std::size_t position() const { return position_; }
  std::span<const std::uint8_t> rest() const { return bytes_.subspan(position_); }

 private:
  template <class T>
  bool Little(T& value, int bytes) {
    if (static_cast<std::size_t>(bytes) > remaining()) return false;
    std::uint64_t result = 0;
    for (int i = 0; i < bytes; ++i) {
      result |= static_cast<std::uint64_t>(bytes_[position_ + static_cast<std::size_t>(i)])
                << (8 * i);
    }
    position_ += static_cast<std::size_t>(bytes);
    value = static_cast<T>(result);
    return true;
  }
  std::span<const std::uint8_t> bytes_;
  std::size_t position_ = 0;
};

}  // namespace doa::mcap
