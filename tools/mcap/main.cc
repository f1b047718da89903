// doa-mcap: looks at and makes doa-slam recordings (mcap/README.md).
//   doa-mcap info FILE.mcap          channels, message counts and time span, chunks, CRCs checked,
//                                    and whether the file was closed (exit 1 on a corrupt file)
//   doa-mcap convert DIR OUT.mcap    a replay folder (docs/replay-format.md) as a recording
//       [--compression zstd|none]
#include <cstdio>
#include <cstring>
#include <map>
#include <string>

#include "mcap/folder_to_mcap.h"
#include "mcap/mcap_reader.h"

namespace {

int Usage(std::FILE* out) {
  std::fputs(
      "usage: doa-mcap info FILE.mcap\n"
      "       doa-mcap convert DIR OUT.mcap [--compression zstd|none]\n",
      out);
  return out == stdout ? 0 : 2;
}

int Info(const std::string& path) {
  auto reader = doa::mcap::McapReader::Open(path);
  if (!reader.ok()) {
    std::fprintf(stderr, "doa-mcap: %s\n", reader.error().message.c_str());
    return 1;
  }
  struct Count {
    std::uint64_t messages = 0;
    std::uint64_t bytes = 0;
    std::uint64_t first_ns = 0;
    std::uint64_t last_ns = 0;
  };
  std::map<std::uint16_t, Count> counts;
  doa::mcap::MessageView message;
  for (;;) {
    auto next = (*reader)->Next(message);
    if (!next.ok()) {
      std::fprintf(stderr, "doa-mcap: %s\n", next.error().message.c_str());
      return 1;
    }
    if (!*next) break;
    Count& count = counts[message.channel->id];
    if (count.messages == 0) count.first_ns = message.log_time_ns;
    ++count.messages;
    count.bytes += message.data.size();
    count.last_ns = message.log_time_ns;
  }
  const doa::mcap::McapReader& r = **reader;
  std::printf("file %s\nlibrary %s\n", path.c_str(), r.library().c_str());
  for (const auto& [id, channel] : r.channels()) {
    const Count& count = counts[id];
    const auto schema = r.schemas().find(channel.schema_id);
    std::printf(
        "channel %u %s encoding=%s schema=%s messages=%llu bytes=%llu span_s=%.3f\n", id,
        channel.topic.c_str(), channel.message_encoding.c_str(),
        schema != r.schemas().end() ? schema->second.name.c_str() : "-",
        static_cast<unsigned long long>(count.messages),
        static_cast<unsigned long long>(count.bytes),
        count.messages > 1 ? static_cast<double>(count.last_ns - count.first_ns) * 1e-9 : 0.0);
  }
  for (const doa::mcap::Metadata& metadata : r.metadata()) {
    std::printf("metadata %s (%zu keys)\n", metadata.name.c_str(), metadata.values.size());
  }
  const doa::mcap::ReaderStats& stats = r.stats();
  std::printf(
      "messages=%llu chunks=%llu chunk_crcs_checked=%llu data_crc=%s summary_crc=%s "
      "closed=%s\n",
      static_cast<unsigned long long>(stats.messages),
      static_cast<unsigned long long>(stats.chunks),
      static_cast<unsigned long long>(stats.chunk_crcs_checked),
      stats.data_crc_checked ? "ok" : "absent", stats.summary_crc_checked ? "ok" : "absent",
      r.complete() ? "yes" : "no");
  if (r.truncated()) std::printf("note: %s\n", r.end_note().c_str());
  return 0;
}

int Convert(int argc, char** argv) {
  if (argc < 4) return Usage(stderr);
  doa::mcap::WriterOptions options;
  for (int i = 4; i < argc; ++i) {
    if (std::strcmp(argv[i], "--compression") == 0 && i + 1 < argc) {
      const std::string value = argv[++i];
      if (value == "none") {
        options.compression = doa::mcap::Compression::kNone;
      } else if (value != "zstd") {
        std::fprintf(stderr, "doa-mcap: --compression must be zstd or none\n");
        return 2;
      }
    } else {
      std::fprintf(stderr, "doa-mcap: unknown option '%s'\n", argv[i]);
      return 2;
    }
  }
  auto summary = doa::mcap::ConvertReplayFolder(argv[2], argv[3], options);
  if (!summary.ok()) {
    std::fprintf(stderr, "doa-mcap: %s\n", summary.error().message.c_str());
    return 1;
  }
  std::printf(
      "lidar_messages=%llu can_messages=%llu ground_truth_messages=%llu bytes=%llu out=%s\n",
      static_cast<unsigned long long>(summary->lidar_messages),
      static_cast<unsigned long long>(summary->can_messages),
      static_cast<unsigned long long>(summary->ground_truth_messages),
      static_cast<unsigned long long>(summary->file_bytes), argv[3]);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return Usage(stderr);
  const std::string command = argv[1];
  if (command == "--help" || command == "-h") return Usage(stdout);
  if (command == "info" && argc == 3) return Info(argv[2]);
  if (command == "convert") return Convert(argc, argv);
  return Usage(stderr);
}
