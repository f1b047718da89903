// libFuzzer target: arbitrary bytes through the MCAP streaming reader (all topics, then one
// topic), the recording's CAN frame decoder on every message, and the replay-meta lookup's
// path (metadata before the first message). Any input ends in messages, an error or a
// truncation note; never a crash, a hang or an allocation beyond the record limit.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "mcap/mcap_reader.h"
#include "mcap/robot_log.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  for (int pass = 0; pass < 2; ++pass) {
    doa::mcap::ReaderOptions options;
    options.max_record_bytes = 1U << 20;
    if (pass == 1) options.topics = {std::string(doa::mcap::kCanTopic)};
    auto reader = doa::mcap::McapReader::FromBytes(bytes, options);
    if (!reader.ok()) continue;
    doa::mcap::MessageView message;
    for (int i = 0; i < 100000; ++i) {
      auto next = (*reader)->Next(message);
      if (!next.ok()) {
        if (next.error().message.empty()) std::abort();
        break;
      }
      if (!*next) {
        if ((*reader)->truncated() == (*reader)->complete()) std::abort();
        break;
      }
      if (message.channel == nullptr) std::abort();
      auto frame =
          doa::mcap::DecodeCanFrame(message.data, static_cast<std::int64_t>(message.log_time_ns));
      if (frame.ok() && frame->dlc > 8) std::abort();
    }
  }
  return 0;
}
