// Writes an MCAP file as it goes, so that a crash loses at most the chunk being filled: the
// header, schemas, channels and metadata go straight to the data section; messages collect in a
// chunk that is compressed and written (with its message indexes) when it reaches chunk_bytes
// or when the caller flushes it. Close() writes Data End, the summary (schemas, channels,
// statistics, metadata and chunk indexes, summary offsets) and the footer with both CRCs, so
// indexed readers (Foxglove Studio, @mcap/core) open the file directly. A file whose writer was
// killed has no summary; a streaming reader reads it up to its last whole chunk.
//
// Not thread-safe: one thread owns a writer. Writes go through write(2) as each chunk is
// finished (the page cache survives a SIGKILL of the process); Close() also fsyncs.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/result.h"
#include "mcap/checksum.h"
#include "mcap/compression.h"
#include "mcap/mcap_format.h"

namespace doa::mcap {

struct WriterOptions {
  std::string profile;                 // Header.profile ("" : none of the well-known profiles)
  std::string library = "doa-slam";    // Header.library
  std::size_t chunk_bytes = 1U << 20;  // uncompressed records per chunk before it is written
  Compression compression = Compression::kZstd;
  int zstd_level = 3;
  bool fsync_on_close = true;
};

struct WriterStats {
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  std::uint64_t file_bytes = 0;     // written to the file so far
  std::uint64_t message_bytes = 0;  // payload bytes of every message
};

class McapWriter {
 public:
  // Creates (truncates) `path` and writes the magic and the header.
  static Result<std::unique_ptr<McapWriter>> Create(const std::string& path,
                                                    const WriterOptions& options = {});
  ~McapWriter();  // closes the file if Close() was not called (errors are dropped)
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  Result<std::uint16_t> AddSchema(const std::string& name, const std::string& encoding,
                                  const std::string& data);
  // schema_id 0: no schema.
  Result<std::uint16_t> AddChannel(std::uint16_t schema_id, const std::string& topic,
                                   const std::string& message_encoding,
                                   const StringMap& metadata = {});
  Status AddMetadata(const std::string& name, const StringMap& values);

  // Appends a message to the open chunk (written once it is full).
  Status Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
               std::span<const std::uint8_t> data);
  // Writes the open chunk, if it holds anything.
  Status FlushChunk();
  // Flushes, writes Data End, the summary and the footer, fsyncs and closes. Idempotent.
  Status Close();

  const std::string& path() const { return path_; }
  const WriterStats& stats() const { return stats_; }
  std::size_t open_chunk_bytes() const { return chunk_.size(); }
  bool closed() const { return fd_ < 0; }

 private:
  struct ChunkIndexEntry {
    std::uint64_t start_time = 0;
    std::uint64_t end_time = 0;
    std::uint64_t offset = 0;
    std::uint64_t length = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length = 0;
    std::uint64_t compressed_size = 0;
    std::uint64_t uncompressed_size = 0;
  };
  struct MetadataIndexEntry {
    std::uint64_t offset = 0;
    std::uint64_t length = 0;
    std::string name;
  };

  McapWriter(int fd, std::string path, const WriterOptions& options);
  Status Append(std::span<const std::uint8_t> bytes);  // to the file, counted in the data CRC
  std::vector<std::uint8_t> SummaryBytes(std::uint64_t summary_start,
                                         std::vector<std::uint8_t>& offsets) const;

  int fd_;
  std::string path_;
  WriterOptions options_;
  Compressor compressor_;
  Crc32 data_crc_;
  std::uint64_t offset_ = 0;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::map<std::uint16_t, std::uint32_t> sequences_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::vector<MetadataIndexEntry> metadata_;
  std::vector<ChunkIndexEntry> chunk_index_;
  // The open chunk: its records, per-channel (log time, offset) index and time range.
  std::vector<std::uint8_t> chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_messages_;
  std::uint64_t chunk_start_time_ = 0;
  std::uint64_t chunk_end_time_ = 0;
  std::uint64_t start_time_ = 0;
  std::uint64_t end_time_ = 0;
  std::vector<std::uint8_t> compressed_;
  WriterStats stats_;
};

}  // namespace doa::mcap
