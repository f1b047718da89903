// The MCAP writer and the streaming reader: round trips (zstd and uncompressed), the summary
// and both CRCs, a writer that never closed (SIGKILL), a file cut at every byte, corruption at
// every byte, and the limits on hostile lengths.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../daemon/temp_dir.h"
#include "mcap/mcap_reader.h"
#include "mcap/mcap_writer.h"

namespace doa::mcap {
namespace {

using daemon::testing::TempDir;

std::vector<std::uint8_t> ReadBytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
}

struct Written {
  std::uint64_t time_ns;
  std::uint16_t channel;
  std::vector<std::uint8_t> data;
};

// Two channels, `count` messages, small chunks so the file has several.
std::vector<Written> WriteSample(const std::string& path, Compression compression, int count,
                                 bool close = true, std::size_t chunk_bytes = 300) {
  WriterOptions options;
  options.compression = compression;
  options.chunk_bytes = chunk_bytes;
  auto writer = McapWriter::Create(path, options);
  EXPECT_TRUE(writer.ok()) << writer.error().message;
  auto schema = (*writer)->AddSchema("test.Thing", "jsonschema", R"({"type":"object"})");
  EXPECT_TRUE(schema.ok());
  auto json = (*writer)->AddChannel(*schema, "/thing", "json");
  auto raw = (*writer)->AddChannel(0, "/raw", "doa.bytes", {{"unit", "bytes"}});
  EXPECT_TRUE(json.ok() && raw.ok());
  EXPECT_TRUE((*writer)->AddMetadata("doa.test", {{"answer", "42"}, {"k", "v"}}).ok());
  std::vector<Written> written;
  for (int i = 0; i < count; ++i) {
    Written message;
    message.time_ns = 1'000'000'000ULL + static_cast<std::uint64_t>(i) * 1000;
    if (i % 3 == 0) {
      message.channel = *json;
      const std::string text = R"({"i":)" + std::to_string(i) + "}";
      message.data.assign(text.begin(), text.end());
    } else {
      message.channel = *raw;
      message.data.assign(static_cast<std::size_t>(i % 17 + 1), static_cast<std::uint8_t>(i));
    }
    EXPECT_TRUE(
        (*writer)->Write(message.channel, message.time_ns, message.time_ns, message.data).ok());
    written.push_back(std::move(message));
  }
  if (close) {
    EXPECT_TRUE((*writer)->Close().ok());
  } else {
    EXPECT_TRUE((*writer)->FlushChunk().ok());
    // The process "dies" here: the file stays as it is, without summary or footer.
    std::ignore = writer->release();
  }
  return written;
}

void ExpectAllMessages(McapReader& reader, const std::vector<Written>& written) {
  MessageView message;
  std::size_t index = 0;
  for (;;) {
    Result<bool> next = reader.Next(message);
    ASSERT_TRUE(next.ok()) << next.error().message;
    if (!*next) break;
    ASSERT_LT(index, written.size());
    EXPECT_EQ(message.log_time_ns, written[index].time_ns);
    EXPECT_EQ(message.channel->id, written[index].channel);
    EXPECT_EQ(std::vector<std::uint8_t>(message.data.begin(), message.data.end()),
              written[index].data);
    ++index;
  }
  EXPECT_EQ(index, written.size());
}

TEST(Mcap, RoundTripWithSummaryAndCrcs) {
  for (Compression compression : {Compression::kZstd, Compression::kNone}) {
    TempDir dir;
    const std::vector<Written> written = WriteSample(dir.File("a.mcap"), compression, 200);
    auto reader = McapReader::Open(dir.File("a.mcap"));
    ASSERT_TRUE(reader.ok()) << reader.error().message;
    ExpectAllMessages(**reader, written);
    EXPECT_TRUE((*reader)->complete());
    EXPECT_FALSE((*reader)->truncated());
    EXPECT_GT((*reader)->stats().chunks, 3U);
    EXPECT_EQ((*reader)->stats().chunk_crcs_checked, (*reader)->stats().chunks);
    EXPECT_TRUE((*reader)->stats().data_crc_checked);
    EXPECT_TRUE((*reader)->stats().summary_crc_checked);
    ASSERT_EQ((*reader)->channels().size(), 2U);
    EXPECT_EQ((*reader)->channels().at(1).metadata.at("unit"), "bytes");
    ASSERT_EQ((*reader)->schemas().size(), 1U);
    EXPECT_EQ((*reader)->schemas().at(1).name, "test.Thing");
    const Metadata* metadata = (*reader)->FindMetadata("doa.test");
    ASSERT_NE(metadata, nullptr);
    EXPECT_EQ(metadata->values.at("answer"), "42");
    ASSERT_TRUE((*reader)->statistics().has_value());
    const Statistics& stats = *(*reader)->statistics();
    EXPECT_EQ(stats.message_count, 200U);
    EXPECT_EQ(stats.channel_message_counts.at(0) + stats.channel_message_counts.at(1), 200U);
    EXPECT_EQ(stats.chunk_count, (*reader)->stats().chunks);
    EXPECT_EQ(stats.message_start_time, written.front().time_ns);
    EXPECT_EQ(stats.message_end_time, written.back().time_ns);
  }
}

TEST(Mcap, TopicFilter) {
  TempDir dir;
  WriteSample(dir.File("a.mcap"), Compression::kZstd, 30);
  ReaderOptions options;
  options.topics = {"/thing"};
  auto reader = McapReader::Open(dir.File("a.mcap"), options);
  ASSERT_TRUE(reader.ok());
  MessageView message;
  int count = 0;
  while (*(*reader)->Next(message)) {
    EXPECT_EQ(message.channel->topic, "/thing");
    ++count;
  }
  EXPECT_EQ(count, 10);
}

TEST(Mcap, UnclosedFileIsReadToItsLastChunk) {
  TempDir dir;
  const std::vector<Written> written =
      WriteSample(dir.File("killed.mcap"), Compression::kZstd, 120, /*close=*/false);
  auto reader = McapReader::Open(dir.File("killed.mcap"));
  ASSERT_TRUE(reader.ok());
  ExpectAllMessages(**reader, written);
  EXPECT_TRUE((*reader)->truncated());
  EXPECT_NE((*reader)->end_note().find("not closed"), std::string::npos) << (*reader)->end_note();
}

// A cut anywhere: never an error past the magic, and every message of every whole chunk.
TEST(Mcap, CutAtEveryByte) {
  TempDir dir;
  const std::vector<Written> written = WriteSample(dir.File("a.mcap"), Compression::kZstd, 60);
  const std::vector<std::uint8_t> bytes = ReadBytes(dir.File("a.mcap"));
  ASSERT_GT(bytes.size(), 500U);
  std::size_t previous = 0;
  for (std::size_t cut = 0; cut <= bytes.size(); ++cut) {
    auto reader = McapReader::FromBytes(std::span(bytes).first(cut));
    if (cut < kMagic.size()) {
      ASSERT_FALSE(reader.ok());
      EXPECT_NE(reader.error().message.find("not an MCAP file"), std::string::npos);
      continue;
    }
    ASSERT_TRUE(reader.ok()) << cut;
    Result<std::uint64_t> count = (*reader)->Skim();
    ASSERT_TRUE(count.ok()) << "cut at " << cut << ": " << count.error().message;
    EXPECT_GE(*count, previous) << "a longer prefix never yields fewer messages";
    previous = *count;
    if (cut < bytes.size()) {
      EXPECT_TRUE((*reader)->truncated()) << cut;
    } else {
      EXPECT_TRUE((*reader)->complete());
      EXPECT_EQ(*count, written.size());
    }
  }
}

// A flipped byte anywhere: an error or fewer/different messages, never a crash or a hang.
TEST(Mcap, CorruptionAtEveryByteIsAnErrorOrHarmless) {
  TempDir dir;
  WriteSample(dir.File("a.mcap"), Compression::kZstd, 40);
  const std::vector<std::uint8_t> bytes = ReadBytes(dir.File("a.mcap"));
  int errors = 0;
  for (std::size_t at = 0; at < bytes.size(); ++at) {
    std::vector<std::uint8_t> corrupt = bytes;
    corrupt[at] ^= 0x5A;
    auto reader = McapReader::FromBytes(corrupt);
    if (!reader.ok()) {
      ++errors;
      continue;
    }
    Result<std::uint64_t> count = (*reader)->Skim();
    if (!count.ok()) {
      ++errors;
      EXPECT_FALSE(count.error().message.empty());
    }
  }
  // The CRCs catch most flips (a few land in fields no reader checks, e.g. timestamps).
  EXPECT_GT(errors, static_cast<int>(bytes.size() * 8 / 10));
}

TEST(Mcap, ClearErrors) {
  const std::vector<std::uint8_t> not_mcap = {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l'};
  auto bad = McapReader::FromBytes(not_mcap);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("not an MCAP file"), std::string::npos);

  // A header record claiming more than the reader's limit, with the bytes present.
  std::vector<std::uint8_t> huge(kMagic.begin(), kMagic.end());
  huge.push_back(0x01);
  const std::uint64_t length = 4096;
  for (int i = 0; i < 8; ++i) huge.push_back(static_cast<std::uint8_t>(length >> (8 * i)));
  huge.resize(huge.size() + length);
  ReaderOptions options;
  options.max_record_bytes = 1024;
  auto reader = McapReader::FromBytes(huge, options);
  ASSERT_TRUE(reader.ok());
  Result<std::uint64_t> count = (*reader)->Skim();
  ASSERT_FALSE(count.ok());
  EXPECT_NE(count.error().message.find("above the reader's limit"), std::string::npos);

  // The first record must be a header.
  std::vector<std::uint8_t> no_header(kMagic.begin(), kMagic.end());
  no_header.push_back(0x0F);
  for (int i = 0; i < 8; ++i) no_header.push_back(i == 0 ? 4 : 0);
  no_header.insert(no_header.end(), {0, 0, 0, 0});
  auto headless = McapReader::FromBytes(no_header);
  ASSERT_TRUE(headless.ok());
  Result<std::uint64_t> none = (*headless)->Skim();
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("not a Header"), std::string::npos);
}

TEST(Mcap, UnsupportedCompressionIsNamed) {
  TempDir dir;
  WriteSample(dir.File("a.mcap"), Compression::kZstd, 5);
  std::vector<std::uint8_t> bytes = ReadBytes(dir.File("a.mcap"));
  // Rename the first chunk's "zstd" to "lz4 " (same length, so the layout holds).
  const std::string zstd = "zstd";
  const auto it = std::search(bytes.begin(), bytes.end(), zstd.begin(), zstd.end());
  ASSERT_NE(it, bytes.end());
  std::copy_n("lz4x", 4, it);
  auto reader = McapReader::FromBytes(bytes);
  ASSERT_TRUE(reader.ok());
  Result<std::uint64_t> count = (*reader)->Skim();
  ASSERT_FALSE(count.ok());
  EXPECT_NE(count.error().message.find("\"lz4x\" is not supported"), std::string::npos)
      << count.error().message;
}

TEST(Mcap, WriterReportsErrors) {
  auto writer = McapWriter::Create("/nonexistent-dir/x.mcap");
  ASSERT_FALSE(writer.ok());
  EXPECT_NE(writer.error().message.find("/nonexistent-dir/x.mcap"), std::string::npos);
  TempDir dir;
  auto ok = McapWriter::Create(dir.File("a.mcap"));
  ASSERT_TRUE(ok.ok());
  EXPECT_FALSE((*ok)->Write(3, 1, 1, {}).ok()) << "unknown channel";
  EXPECT_TRUE((*ok)->Close().ok());
  EXPECT_FALSE((*ok)->Write(0, 1, 1, {}).ok()) << "closed";
  EXPECT_TRUE((*ok)->Close().ok()) << "idempotent";
}

}  // namespace
}  // namespace doa::mcap
