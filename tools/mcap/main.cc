// doa-mcap: looks at and makes doa-slam recordings (mcap/README.md).
//   doa-mcap info FILE.mcap          channels, message counts and time span, chunks, CRCs checked,
//                                    and whether the file was closed (exit 1 on a corrupt file)
//   doa-mcap convert DIR OUT.mcap    a replay folder (docs/replay-format.md) as a recording
//       [--compression zstd|none]
#include <cstdio>
#include <map>
#include <string>

#include "common/command_line.h"
#include "mcap/folder_to_mcap.h"
#include "mcap/mcap_reader.h"

namespace {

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

int Convert(const std::string& folder, const std::string& out, const std::string& compression) {
  doa::mcap::WriterOptions options;
  if (compression == "none") options.compression = doa::mcap::Compression::kNone;
  auto summary = doa::mcap::ConvertReplayFolder(folder, out, options);
  if (!summary.ok()) {
    std::fprintf(stderr, "doa-mcap: %s\n", summary.error().message.c_str());
    return 1;
  }
  std::printf(
      "lidar_messages=%llu can_messages=%llu ground_truth_messages=%llu bytes=%llu out=%s\n",
      static_cast<unsigned long long>(summary->lidar_messages),
      static_cast<unsigned long long>(summary->can_messages),
      static_cast<unsigned long long>(summary->ground_truth_messages),
      static_cast<unsigned long long>(summary->file_bytes), out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Looks at and makes doa-slam recordings (mcap/README.md).", "doa-mcap"};
  app.require_subcommand(1);
  std::string file;
  CLI::App* info = app.add_subcommand(
      "info",
      "Channels, message counts and time span, chunks, CRCs checked, and whether the file was "
      "closed (exit 1 on a corrupt file).");
  info->add_option("FILE", file, "the recording (.mcap)")->required();
  std::string folder;
  std::string out;
  std::string compression = "zstd";
  CLI::App* convert =
      app.add_subcommand("convert", "A replay folder (docs/replay-format.md) as a recording.");
  convert->add_option("DIR", folder, "the replay folder")->required();
  convert->add_option("OUT", out, "the recording to write (.mcap)")->required();
  convert->add_option("--compression", compression, "chunk compression")
      ->capture_default_str()
      ->check(CLI::IsMember({"zstd", "none"}));
  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;
  return doa::cli::RunGiven({{info, [&] { return Info(file); }},
                             {convert, [&] { return Convert(folder, out, compression); }}});
}
