// The MCAP container format (mcap.dev/spec, major version 0): magic, record opcodes and the
// records this project reads and writes. A file is
//   <magic><Header><data section: Schema, Channel, Metadata, Chunk + Message Index, ...><Data End>
//   [<summary section>][<summary offset section>]<Footer><magic>
// with every record <opcode u8><content length u64><content>, integers little-endian.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <span>
#include <string>

namespace doa::mcap {

inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
// Opcode (1 byte) + content length (8 bytes).
inline constexpr std::size_t kRecordPrefixBytes = 9;

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

enum class Compression : std::uint8_t { kNone, kZstd };
// The chunk's compression field: "" or "zstd".
const char* CompressionName(Compression compression);

using StringMap = std::map<std::string, std::string>;

struct Schema {
  std::uint16_t id = 0;  // never 0
  std::string name;      // e.g. "foxglove.PoseInFrame"
  std::string encoding;  // "jsonschema", "" (none)
  std::string data;      // the schema text
  friend bool operator==(const Schema&, const Schema&) = default;
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  // 0: no schema
  std::string topic;
  std::string message_encoding;  // "json", or this project's "doa.m10p-bytes", ...
  StringMap metadata;
  friend bool operator==(const Channel&, const Channel&) = default;
};

struct Metadata {
  std::string name;
  StringMap values;
};

// The summary's Statistics record.
struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

// One message as a reader hands it out; `data` stays valid until the reader's next call.
struct MessageView {
  const Channel* channel = nullptr;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::span<const std::uint8_t> data;
};

}  // namespace doa::mcap
