#include "mcap/mcap_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>

#include "mcap/byte_io.h"

namespace doa::mcap {
namespace {

std::string Errno(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

// A Schema / Channel record: the same bytes in the data section and in the summary.
void WriteSchemaRecord(ByteWriter& out, const Schema& schema) {
  const std::size_t record = out.BeginRecord(Opcode::kSchema);
  out.U16(schema.id);
  out.String(schema.name);
  out.String(schema.encoding);
  out.String(schema.data);
  out.FinishRecord(record);
}

void WriteChannelRecord(ByteWriter& out, const Channel& channel) {
  const std::size_t record = out.BeginRecord(Opcode::kChannel);
  out.U16(channel.id);
  out.U16(channel.schema_id);
  out.String(channel.topic);
  out.String(channel.message_encoding);
  out.Map(channel.metadata);
  out.FinishRecord(record);
}

}  // namespace

McapWriter::McapWriter(int fd, std::string path, const WriterOptions& options)
    : fd_(fd), path_(std::move(path)), options_(options), compressor_(options.zstd_level) {}

McapWriter::~McapWriter() {
  if (fd_ >= 0) (void)Close();
}

Result<std::unique_ptr<McapWriter>> McapWriter::Create(const std::string& path,
                                                       const WriterOptions& options) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Error{Errno("cannot create", path)};
  std::unique_ptr<McapWriter> writer(new McapWriter(fd, path, options));
  std::vector<std::uint8_t> bytes(kMagic.begin(), kMagic.end());
  ByteWriter out(bytes);
  const std::size_t header = out.BeginRecord(Opcode::kHeader);
  out.String(options.profile);
  out.String(options.library);
  out.FinishRecord(header);
  if (Status s = writer->Append(bytes); !s) return s.error();
  writer->chunk_.reserve(options.chunk_bytes + 4096);
  return writer;
}

Status McapWriter::Append(std::span<const std::uint8_t> bytes) {
  if (fd_ < 0) return Error{path_ + ": the recording is closed"};
  data_crc_.Update(bytes);
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return Error{Errno("cannot write", path_)};
    }
    bytes = bytes.subspan(static_cast<std::size_t>(n));
    offset_ += static_cast<std::uint64_t>(n);
  }
  stats_.file_bytes = offset_;
  return Status::Ok();
}

Result<std::uint16_t> McapWriter::AddSchema(const std::string& name, const std::string& encoding,
                                            const std::string& data) {
  if (schemas_.size() >= std::numeric_limits<std::uint16_t>::max() - 1) {
    return Error{"too many schemas"};
  }
  Schema schema{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  std::vector<std::uint8_t> bytes;
  ByteWriter out(bytes);
  WriteSchemaRecord(out, schema);
  if (Status s = Append(bytes); !s) return s.error();
  schemas_.push_back(std::move(schema));
  return schemas_.back().id;
}

Result<std::uint16_t> McapWriter::AddChannel(std::uint16_t schema_id, const std::string& topic,
                                             const std::string& message_encoding,
                                             const StringMap& metadata) {
  if (schema_id > schemas_.size()) return Error{"channel " + topic + ": unknown schema id"};
  if (channels_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    return Error{"too many channels"};
  }
  Channel channel{static_cast<std::uint16_t>(channels_.size()), schema_id, topic, message_encoding,
                  metadata};
  std::vector<std::uint8_t> bytes;
  ByteWriter out(bytes);
  WriteChannelRecord(out, channel);
  if (Status s = Append(bytes); !s) return s.error();
  channels_.push_back(std::move(channel));
  return channels_.back().id;
}

Status McapWriter::AddMetadata(const std::string& name, const StringMap& values) {
  std::vector<std::uint8_t> bytes;
  ByteWriter out(bytes);
  const std::size_t record = out.BeginRecord(Opcode::kMetadata);
  out.String(name);
  out.Map(values);
  out.FinishRecord(record);
  const std::uint64_t offset = offset_;
  if (Status s = Append(bytes); !s) return s;
  metadata_.push_back({offset, bytes.size(), name});
  return Status::Ok();
}

Status McapWriter::Write(std::uint16_t channel_id, std::uint64_t log_time_ns,
                         std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
  if (fd_ < 0) return Error{path_ + ": the recording is closed"};
  if (channel_id >= channels_.size()) {
    return Error{"message on unknown channel " + std::to_string(channel_id)};
  }
  const std::uint64_t offset = chunk_.size();
  ByteWriter out(chunk_);
  const std::size_t record = out.BeginRecord(Opcode::kMessage);
  out.U16(channel_id);
  out.U32(sequences_[channel_id]++);
  out.U64(log_time_ns);
  out.U64(publish_time_ns);
  out.Raw(data);
  out.FinishRecord(record);
  chunk_messages_[channel_id].emplace_back(log_time_ns, offset);
  if (offset == 0) {
    chunk_start_time_ = log_time_ns;
    chunk_end_time_ = log_time_ns;
  }
  chunk_start_time_ = std::min(chunk_start_time_, log_time_ns);
  chunk_end_time_ = std::max(chunk_end_time_, log_time_ns);
  if (stats_.messages == 0) {
    start_time_ = log_time_ns;
    end_time_ = log_time_ns;
  }
  start_time_ = std::min(start_time_, log_time_ns);
  end_time_ = std::max(end_time_, log_time_ns);
  ++stats_.messages;
  ++channel_counts_[channel_id];
  stats_.message_bytes += data.size();
  if (chunk_.size() >= options_.chunk_bytes) return FlushChunk();
  return Status::Ok();
}

Status McapWriter::FlushChunk() {
  if (chunk_.empty()) return Status::Ok();
  const std::uint32_t crc = Crc32Of(chunk_);
  std::span<const std::uint8_t> records = chunk_;
  if (options_.compression == Compression::kZstd) {
    if (Status s = compressor_.Compress(chunk_, compressed_); !s) return s;
    records = compressed_;
  }
  std::vector<std::uint8_t> bytes;
  bytes.reserve(records.size() + 256);
  ByteWriter out(bytes);
  const std::size_t record = out.BeginRecord(Opcode::kChunk);
  out.U64(chunk_start_time_);
  out.U64(chunk_end_time_);
  out.U64(chunk_.size());
  out.U32(crc);
  out.String(CompressionName(options_.compression));
  out.U64(records.size());
  out.Raw(records);
  out.FinishRecord(record);
  ChunkIndexEntry entry;
  entry.start_time = chunk_start_time_;
  entry.end_time = chunk_end_time_;
  entry.offset = offset_;
  entry.length = bytes.size();
  entry.compressed_size = records.size();
  entry.uncompressed_size = chunk_.size();
  for (const auto& [channel_id, messages] : chunk_messages_) {
    entry.index_offsets[channel_id] = offset_ + bytes.size();
    const std::size_t index = out.BeginRecord(Opcode::kMessageIndex);
    out.U16(channel_id);
    out.U32(static_cast<std::uint32_t>(messages.size() * 16));
    for (const auto& [log_time, message_offset] : messages) {
      out.U64(log_time);
      out.U64(message_offset);
    }
    out.FinishRecord(index);
  }
  entry.index_length = offset_ + bytes.size() - entry.offset - entry.length;
  // One write per chunk: the chunk and its indexes land together.
  if (Status s = Append(bytes); !s) return s;
  chunk_index_.push_back(std::move(entry));
  chunk_.clear();
  chunk_messages_.clear();
  ++stats_.chunks;
  return Status::Ok();
}

std::vector<std::uint8_t> McapWriter::SummaryBytes(std::uint64_t summary_start,
                                                   std::vector<std::uint8_t>& offsets) const {
  std::vector<std::uint8_t> bytes;
  ByteWriter out(bytes);
  ByteWriter offset_out(offsets);
  std::size_t group_start = 0;
  const auto end_group = [&](Opcode opcode) {
    if (bytes.size() == group_start) return;
    const std::size_t record = offset_out.BeginRecord(Opcode::kSummaryOffset);
    offset_out.U8(static_cast<std::uint8_t>(opcode));
    offset_out.U64(summary_start + group_start);
    offset_out.U64(bytes.size() - group_start);
    offset_out.FinishRecord(record);
    group_start = bytes.size();
  };
  for (const Schema& schema : schemas_) {
    WriteSchemaRecord(out, schema);
  }
  end_group(Opcode::kSchema);
  for (const Channel& channel : channels_) {
    WriteChannelRecord(out, channel);
  }
  end_group(Opcode::kChannel);
  {
    const std::size_t record = out.BeginRecord(Opcode::kStatistics);
    out.U64(stats_.messages);
    out.U16(static_cast<std::uint16_t>(schemas_.size()));
    out.U32(static_cast<std::uint32_t>(channels_.size()));
    out.U32(0);  // attachments
    out.U32(static_cast<std::uint32_t>(metadata_.size()));
    out.U32(static_cast<std::uint32_t>(chunk_index_.size()));
    out.U64(start_time_);
    out.U64(end_time_);
    out.U32(static_cast<std::uint32_t>(channel_counts_.size() * 10));
    for (const auto& [channel_id, count] : channel_counts_) {
      out.U16(channel_id);
      out.U64(count);
    }
    out.FinishRecord(record);
  }
  end_group(Opcode::kStatistics);
  for (const MetadataIndexEntry& entry : metadata_) {
    const std::size_t record = out.BeginRecord(Opcode::kMetadataIndex);
    out.U64(entry.offset);
    out.U64(entry.length);
    out.String(entry.name);
    out.FinishRecord(record);
  }
  end_group(Opcode::kMetadataIndex);
  for (const ChunkIndexEntry& entry : chunk_index_) {
    const std::size_t record = out.BeginRecord(Opcode::kChunkIndex);
    out.U64(entry.start_time);
    out.U64(entry.end_time);
    out.U64(entry.offset);
    out.U64(entry.length);
    out.U32(static_cast<std::uint32_t>(entry.index_offsets.size() * 10));
    for (const auto& [channel_id, offset] : entry.index_offsets) {
      out.U16(channel_id);
      out.U64(offset);
    }
    out.U64(entry.index_length);
    out.String(CompressionName(options_.compression));
    out.U64(entry.compressed_size);
    out.U64(entry.uncompressed_size);
    out.FinishRecord(record);
  }
  end_group(Opcode::kChunkIndex);
  return bytes;
}

Status McapWriter::Close() {
  if (fd_ < 0) return Status::Ok();
  Status result = FlushChunk();
  if (result.ok()) {
    std::vector<std::uint8_t> data_end;
    ByteWriter out(data_end);
    const std::size_t record = out.BeginRecord(Opcode::kDataEnd);
    out.U32(data_crc_.value());  // every byte before this record
    out.FinishRecord(record);
    result = Append(data_end);
  }
  if (result.ok()) {
    const std::uint64_t summary_start = offset_;
    std::vector<std::uint8_t> offsets;
    std::vector<std::uint8_t> tail = SummaryBytes(summary_start, offsets);
    const std::uint64_t summary_offset_start = summary_start + tail.size();
    tail.insert(tail.end(), offsets.begin(), offsets.end());
    ByteWriter out(tail);
    out.U8(static_cast<std::uint8_t>(Opcode::kFooter));
    out.U64(8 + 8 + 4);
    out.U64(summary_start);
    out.U64(offsets.empty() ? 0 : summary_offset_start);
    const std::uint32_t summary_crc = Crc32Of(tail);  // up to and including summary_offset_start
    out.U32(summary_crc);
    out.Raw(std::span<const std::uint8_t>(kMagic));
    result = Append(tail);
  }
  if (result.ok() && options_.fsync_on_close && ::fsync(fd_) != 0) {
    result = Error{Errno("cannot fsync", path_)};
  }
  if (::close(fd_) != 0 && result.ok()) result = Error{Errno("cannot close", path_)};
  fd_ = -1;
  return result;
}

}  // namespace doa::mcap
