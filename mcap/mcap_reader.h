// Reads an MCAP file front to back (no index needed), so it also reads a recording whose writer
// was killed: every message of every whole chunk comes out, and the end says where and why the
// file stops. Checked: magic, record lengths against the file, each chunk's CRC and size, the
// data-section CRC at Data End and the summary CRC at the footer (when not 0), schema and channel
// references. Corruption is an Error naming the offset; a file that simply ends early is not an
// error but an end with truncated() set. Handles zstd and uncompressed chunks.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/result.h"
#include "mcap/mcap_format.h"

namespace doa::mcap {

class ReaderInput;  // mcap/reader_input.h: where the bytes come from (a file or memory)

struct ReaderOptions {
  // Largest record (and decompressed chunk) accepted: bounds memory on hostile input.
  std::uint64_t max_record_bytes = 256ULL << 20;
  bool verify_crcs = true;
  // Only messages of these topics are handed out (empty: all); other chunks are still read.
  std::vector<std::string> topics;
};

struct ReaderStats {
  std::uint64_t messages = 0;  // handed out
  std::uint64_t chunks = 0;
  std::uint64_t chunk_crcs_checked = 0;
  bool data_crc_checked = false;
  bool summary_crc_checked = false;
  std::uint64_t bytes = 0;  // consumed so far
};

class McapReader {
 public:
  static Result<std::unique_ptr<McapReader>> Open(const std::string& path,
                                                  const ReaderOptions& options = {});
  // Reads from memory the caller keeps alive (tests, fuzzing).
  static Result<std::unique_ptr<McapReader>> FromBytes(std::span<const std::uint8_t> bytes,
                                                       const ReaderOptions& options = {});
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  // The next message: true; false at the end (complete() or truncated()); an Error on corrupt
  // input (later calls repeat it).
  Result<bool> Next(MessageView& out);
  // Reads to the end, keeping schemas, channels, metadata and the statistics.
  Result<std::uint64_t> Skim();

  bool complete() const { return complete_; }    // footer and trailing magic read
  bool truncated() const { return truncated_; }  // the file ends before its footer
  // Why and where the file ended early ("" when complete).
  const std::string& end_note() const { return end_note_; }
  const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  const std::vector<Metadata>& metadata() const { return metadata_; }
  // The first metadata record of that name.
  const Metadata* FindMetadata(const std::string& name) const;
  const std::optional<Statistics>& statistics() const { return statistics_; }
  const ReaderStats& stats() const { return stats_; }
  const std::string& library() const { return library_; }
  const std::string& source_name() const { return source_name_; }

 private:
  McapReader(std::unique_ptr<ReaderInput> input, std::string source_name,
             const ReaderOptions& options);
  Status ReadMagic();
  // Reads the next top-level record into record_; false at the end of the input.
  Result<bool> ReadRecord();
  Status HandleTopLevel(MessageView& out, bool& have_message);
  Status HandleInner(std::uint8_t opcode, std::span<const std::uint8_t> content,
                     std::uint64_t offset, MessageView& out, bool& have_message);
  Status ParseSchema(std::span<const std::uint8_t> content, std::uint64_t offset);
  Status ParseChannel(std::span<const std::uint8_t> content, std::uint64_t offset);
  Status ParseMessage(std::span<const std::uint8_t> content, std::uint64_t offset, MessageView& out,
                      bool& have_message);
  Status OpenChunk(std::span<const std::uint8_t> content, std::uint64_t offset);
  Error Fail(std::string message);
  void EndTruncated(std::string note);
  bool Wanted(const Channel& channel) const;

  std::unique_ptr<ReaderInput> input_;
  std::string source_name_;
  ReaderOptions options_;
  std::optional<Error> error_;
  bool complete_ = false;
  bool truncated_ = false;
  bool header_seen_ = false;
  bool in_summary_ = false;
  std::string end_note_;
  std::string library_;
  std::uint64_t offset_ = 0;         // of the next top-level record
  std::uint64_t record_offset_ = 0;  // of the record in record_
  std::uint8_t record_opcode_ = 0;
  std::vector<std::uint8_t> record_;
  std::vector<std::uint8_t> chunk_;  // decompressed records of the open chunk
  std::size_t chunk_position_ = 0;
  bool in_chunk_ = false;
  std::uint64_t chunk_offset_ = 0;
  struct CrcState;
  std::unique_ptr<CrcState> crc_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<Metadata> metadata_;
  std::optional<Statistics> statistics_;
  ReaderStats stats_;
  struct Codec;
  std::unique_ptr<Codec> codec_;
};

}  // namespace doa::mcap
