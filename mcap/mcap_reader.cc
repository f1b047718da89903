#include "mcap/mcap_reader.h"

#include <fcntl.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "mcap/byte_io.h"
#include "mcap/checksum.h"
#include "mcap/compression.h"
#include "mcap/reader_input.h"

namespace doa::mcap {

namespace {

std::string At(std::uint64_t offset) { return " at offset " + std::to_string(offset); }

}  // namespace

struct McapReader::CrcState {
  Crc32 data;
  Crc32 summary;
};

struct McapReader::Codec {
  Decompressor decompressor;
};

McapReader::McapReader(std::unique_ptr<ReaderInput> input, std::string source_name,
                       const ReaderOptions& options)
    : input_(std::move(input)),
      source_name_(std::move(source_name)),
      options_(options),
      crc_(std::make_unique<CrcState>()),
      codec_(std::make_unique<Codec>()) {}

McapReader::~McapReader() = default;

Result<std::unique_ptr<McapReader>> McapReader::Open(const std::string& path,
                                                     const ReaderOptions& options) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Error{"cannot open " + path + ": " + std::strerror(errno)};
  std::unique_ptr<McapReader> reader(new McapReader(MakeFdInput(fd, path), path, options));
  if (Status s = reader->ReadMagic(); !s) return s.error();
  return reader;
}

Result<std::unique_ptr<McapReader>> McapReader::FromBytes(std::span<const std::uint8_t> bytes,
                                                          const ReaderOptions& options) {
  std::unique_ptr<McapReader> reader(new McapReader(MakeSpanInput(bytes), "memory", options));
  if (Status s = reader->ReadMagic(); !s) return s.error();
  return reader;
}

Error McapReader::Fail(std::string message) {
  if (!error_) error_ = Error{source_name_ + ": " + std::move(message)};
  return *error_;
}

void McapReader::EndTruncated(std::string note) {
  truncated_ = true;
  end_note_ = std::move(note);
}

const Metadata* McapReader::FindMetadata(const std::string& name) const {
  for (const Metadata& entry : metadata_) {
    if (entry.name == name) return &entry;
  }
  return nullptr;
}

bool McapReader::Wanted(const Channel& channel) const {
  return options_.topics.empty() || std::find(options_.topics.begin(), options_.topics.end(),
                                              channel.topic) != options_.topics.end();
}

Status McapReader::ReadMagic() {
  std::array<std::uint8_t, 8> magic{};
  Result<std::size_t> n = input_->Read(magic.data(), magic.size());
  if (!n.ok()) return Fail(n.error().message);
  if (*n < magic.size() || magic != kMagic) return Fail("not an MCAP file (no MCAP magic)");
  crc_->data.Update(magic);
  offset_ = magic.size();
  stats_.bytes = offset_;
  return Status::Ok();
}

Result<bool> McapReader::ReadRecord() {
  std::array<std::uint8_t, kRecordPrefixBytes> prefix{};
  Result<std::size_t> n = input_->Read(prefix.data(), prefix.size());
  if (!n.ok()) return Fail(n.error().message);
  if (*n == 0) return false;
  record_offset_ = offset_;
  if (*n < prefix.size()) {
    EndTruncated("the file ends inside a record header" + At(offset_) +
                 ": it was not closed by its writer; every message before it was read");
    return false;
  }
  ByteReader header(prefix);
  std::uint64_t length = 0;
  (void)header.U8(record_opcode_);
  (void)header.U64(length);
  if (record_opcode_ == 0) return Fail("invalid record opcode 0" + At(offset_));
  const std::uint64_t remaining = input_->Remaining();
  if (length > remaining) {
    EndTruncated("the file ends inside a record (opcode " + std::to_string(record_opcode_) + ", " +
                 std::to_string(length) + " bytes, " + std::to_string(remaining) +
                 " present) that starts" + At(offset_) +
                 ": it was not closed by its writer; every message before it was read");
    return false;
  }
  if (length > options_.max_record_bytes) {
    return Fail("record of " + std::to_string(length) + " bytes" + At(offset_) +
                " is above the reader's limit of " + std::to_string(options_.max_record_bytes));
  }
  record_.resize(static_cast<std::size_t>(length));
  Result<std::size_t> got = input_->Read(record_.data(), record_.size());
  if (!got.ok()) return Fail(got.error().message);
  if (*got < record_.size()) {
    EndTruncated("the file ends inside a record that starts" + At(offset_));
    return false;
  }
  // The data-section CRC covers everything before Data End; the summary CRC everything after
  // it up to the footer's summary_offset_start (added when the footer is handled).
  const auto opcode = static_cast<Opcode>(record_opcode_);
  if (!in_summary_ && opcode != Opcode::kDataEnd) {
    crc_->data.Update(prefix);
    crc_->data.Update(record_);
  } else if (in_summary_ && opcode != Opcode::kFooter) {
    crc_->summary.Update(prefix);
    crc_->summary.Update(record_);
  } else if (in_summary_ && opcode == Opcode::kFooter) {
    crc_->summary.Update(prefix);
    crc_->summary.Update(
        std::span<const std::uint8_t>(record_).first(std::min<std::size_t>(16, record_.size())));
  }
  offset_ += kRecordPrefixBytes + length;
  stats_.bytes = offset_;
  return true;
}

Status McapReader::ParseSchema(std::span<const std::uint8_t> content, std::uint64_t offset) {
  ByteReader in(content);
  Schema schema;
  if (!in.U16(schema.id) || !in.String(schema.name) || !in.String(schema.encoding) ||
      !in.String(schema.data)) {
    return Fail("malformed Schema record" + At(offset));
  }
  if (schema.id == 0) return Status::Ok();  // invalid by the spec: ignored
  const auto [it, inserted] = schemas_.emplace(schema.id, schema);
  if (!inserted && !(it->second == schema)) {
    return Fail("schema " + std::to_string(schema.id) + " redefined differently" + At(offset));
  }
  return Status::Ok();
}

Status McapReader::ParseChannel(std::span<const std::uint8_t> content, std::uint64_t offset) {
  ByteReader in(content);
  Channel channel;
  if (!in.U16(channel.id) || !in.U16(channel.schema_id) || !in.String(channel.topic) ||
      !in.String(channel.message_encoding) || !in.Map(channel.metadata)) {
    return Fail("malformed Channel record" + At(offset));
  }
  if (channel.schema_id != 0 && schemas_.count(channel.schema_id) == 0) {
    return Fail("channel " + channel.topic + " refers to unknown schema " +
                std::to_string(channel.schema_id) + At(offset));
  }
  const auto [it, inserted] = channels_.emplace(channel.id, channel);
  if (!inserted && !(it->second == channel)) {
    return Fail("channel " + std::to_string(channel.id) + " redefined differently" + At(offset));
  }
  return Status::Ok();
}

Status McapReader::ParseMessage(std::span<const std::uint8_t> content, std::uint64_t offset,
                                MessageView& out, bool& have_message) {
  ByteReader in(content);
  std::uint16_t channel_id = 0;
  MessageView message;
  if (!in.U16(channel_id) || !in.U32(message.sequence) || !in.U64(message.log_time_ns) ||
      !in.U64(message.publish_time_ns)) {
    return Fail("malformed Message record" + At(offset));
  }
  const auto it = channels_.find(channel_id);
  if (it == channels_.end()) {
    return Fail("message on undefined channel " + std::to_string(channel_id) + At(offset));
  }
  if (!Wanted(it->second)) return Status::Ok();
  message.channel = &it->second;
  message.data = in.rest();
  out = message;
  have_message = true;
  ++stats_.messages;
  return Status::Ok();
}

Status McapReader::OpenChunk(std::span<const std::uint8_t> content, std::uint64_t offset) {
  ByteReader in(content);
  std::uint64_t start_time = 0;
  std::uint64_t end_time = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t crc = 0;
  std::string compression;
  std::uint64_t records_size = 0;
  std::span<const std::uint8_t> records;
  if (!in.U64(start_time) || !in.U64(end_time) || !in.U64(uncompressed_size) || !in.U32(crc) ||
      !in.String(compression) || !in.U64(records_size) || records_size > in.remaining() ||
      !in.Span(static_cast<std::size_t>(records_size), records)) {
    return Fail("malformed Chunk record" + At(offset));
  }
  if (uncompressed_size > options_.max_record_bytes) {
    return Fail("chunk" + At(offset) + " claims " + std::to_string(uncompressed_size) +
                " uncompressed bytes, above the reader's limit");
  }
  if (Status s = codec_->decompressor.Decompress(compression, records, uncompressed_size, chunk_);
      !s) {
    return Fail("chunk" + At(offset) + ": " + s.error().message);
  }
  if (options_.verify_crcs && crc != 0) {
    if (Crc32Of(chunk_) != crc) return Fail("chunk" + At(offset) + ": CRC mismatch");
    ++stats_.chunk_crcs_checked;
  }
  ++stats_.chunks;
  in_chunk_ = true;
  chunk_position_ = 0;
  chunk_offset_ = offset;
  return Status::Ok();
}

Status McapReader::HandleInner(std::uint8_t opcode, std::span<const std::uint8_t> content,
                               std::uint64_t offset, MessageView& out, bool& have_message) {
  switch (static_cast<Opcode>(opcode)) {
    case Opcode::kSchema:
      return ParseSchema(content, offset);
    case Opcode::kChannel:
      return ParseChannel(content, offset);
    case Opcode::kMessage:
      return ParseMessage(content, offset, out, have_message);
    default:
      return Status::Ok();  // records a chunk should not hold are skipped
  }
}

Status McapReader::HandleTopLevel(MessageView& out, bool& have_message) {
  const std::span<const std::uint8_t> content = record_;
  const std::uint64_t offset = record_offset_;
  const auto opcode = static_cast<Opcode>(record_opcode_);
  if (!header_seen_) {
    if (opcode != Opcode::kHeader) return Fail("the first record is not a Header" + At(offset));
    ByteReader in(content);
    std::string profile;
    if (!in.String(profile) || !in.String(library_)) {
      return Fail("malformed Header record" + At(offset));
    }
    header_seen_ = true;
    return Status::Ok();
  }
  switch (opcode) {
    case Opcode::kHeader:
      return Fail("a second Header record" + At(offset));
    case Opcode::kSchema:
      return ParseSchema(content, offset);
    case Opcode::kChannel:
      return ParseChannel(content, offset);
    case Opcode::kMessage:
      return ParseMessage(content, offset, out, have_message);
    case Opcode::kChunk:
      return OpenChunk(content, offset);
    case Opcode::kMetadata: {
      ByteReader in(content);
      Metadata metadata;
      if (!in.String(metadata.name) || !in.Map(metadata.values)) {
        return Fail("malformed Metadata record" + At(offset));
      }
      if (!in_summary_) metadata_.push_back(std::move(metadata));
      return Status::Ok();
    }
    case Opcode::kDataEnd: {
      ByteReader in(content);
      std::uint32_t crc = 0;
      if (!in.U32(crc)) return Fail("malformed Data End record" + At(offset));
      if (options_.verify_crcs && crc != 0) {
        if (crc != crc_->data.value()) return Fail("data section CRC mismatch" + At(offset));
        stats_.data_crc_checked = true;
      }
      in_summary_ = true;
      return Status::Ok();
    }
    case Opcode::kStatistics: {
      ByteReader in(content);
      Statistics s;
      std::uint32_t counts_bytes = 0;
      std::span<const std::uint8_t> counts;
      if (!in.U64(s.message_count) || !in.U16(s.schema_count) || !in.U32(s.channel_count) ||
          !in.U32(s.attachment_count) || !in.U32(s.metadata_count) || !in.U32(s.chunk_count) ||
          !in.U64(s.message_start_time) || !in.U64(s.message_end_time) || !in.U32(counts_bytes) ||
          !in.Span(counts_bytes, counts) || counts_bytes % 10 != 0) {
        return Fail("malformed Statistics record" + At(offset));
      }
      ByteReader entries(counts);
      while (entries.remaining() > 0) {
        std::uint16_t channel = 0;
        std::uint64_t count = 0;
        (void)entries.U16(channel);
        (void)entries.U64(count);
        s.channel_message_counts[channel] = count;
      }
      statistics_ = std::move(s);
      return Status::Ok();
    }
    case Opcode::kFooter: {
      ByteReader in(content);
      std::uint64_t summary_start = 0;
      std::uint64_t summary_offset_start = 0;
      std::uint32_t crc = 0;
      if (!in.U64(summary_start) || !in.U64(summary_offset_start) || !in.U32(crc)) {
        return Fail("malformed Footer record" + At(offset));
      }
      if (options_.verify_crcs && crc != 0 && in_summary_ && summary_start != 0) {
        if (crc != crc_->summary.value()) return Fail("summary CRC mismatch" + At(offset));
        stats_.summary_crc_checked = true;
      }
      std::array<std::uint8_t, 8> magic{};
      Result<std::size_t> n = input_->Read(magic.data(), magic.size());
      if (!n.ok()) return Fail(n.error().message);
      if (*n < magic.size()) {
        EndTruncated("the file ends inside its trailing magic" + At(offset_));
        return Status::Ok();
      }
      if (magic != kMagic) return Fail("bad trailing magic" + At(offset_));
      offset_ += magic.size();
      stats_.bytes = offset_;
      complete_ = true;
      return Status::Ok();
    }
    default:
      return Status::Ok();  // indexes, attachments, summary offsets, future records
  }
}

Result<bool> McapReader::Next(MessageView& out) {
  if (error_) return *error_;
  for (;;) {
    bool have_message = false;
    if (in_chunk_) {
      if (chunk_position_ >= chunk_.size()) {
        in_chunk_ = false;
        continue;
      }
      ByteReader in(std::span<const std::uint8_t>(chunk_).subspan(chunk_position_));
      std::uint8_t opcode = 0;
      std::uint64_t length = 0;
      std::span<const std::uint8_t> content;
      if (!in.U8(opcode) || !in.U64(length) || length > in.remaining() ||
          !in.Span(static_cast<std::size_t>(length), content)) {
        return Fail("chunk" + At(chunk_offset_) + ": a record overruns the chunk at byte " +
                    std::to_string(chunk_position_));
      }
      const std::uint64_t inner_offset = chunk_position_;
      chunk_position_ += kRecordPrefixBytes + static_cast<std::size_t>(length);
      if (Status s = HandleInner(opcode, content, chunk_offset_, out, have_message); !s) {
        return s.error();
      }
      static_cast<void>(inner_offset);
      if (have_message) return true;
      continue;
    }
    if (complete_ || truncated_) return false;
    Result<bool> read = ReadRecord();
    if (!read.ok()) return read.error();
    if (!*read) {
      if (!truncated_) {
        EndTruncated("the file ends after " + std::to_string(offset_) +
                     " bytes without a footer: it was not closed by its writer; every message "
                     "in it was read");
      }
      return false;
    }
    if (Status s = HandleTopLevel(out, have_message); !s) return s.error();
    if (have_message) return true;
  }
}

Result<std::uint64_t> McapReader::Skim() {
  MessageView message;
  std::uint64_t count = 0;
  for (;;) {
    Result<bool> next = Next(message);
    if (!next.ok()) return next.error();
    if (!*next) return count;
    ++count;
  }
}

}  // namespace doa::mcap
