// libFuzzer target: the control socket's input side as the daemon runs it. Arbitrary bytes in
// arbitrary chunks through CommandFramer (never more than one chunk plus one line kept, never a
// line over the limit), every framed line through ParseCommand, and the reply-line parsers the
// clients use (a parsed pose line formats back to one that parses the same).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "daemon/command_framer.h"
#include "daemon/control_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace doa::daemon;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  CommandFramer framer;
  std::string line;
  std::size_t at = 0;
  std::size_t chunk = size > 0 ? 1 + data[0] % 97 : 1;
  while (at < size) {
    const std::string_view piece = text.substr(at, chunk);
    at += piece.size();
    chunk = 1 + (chunk * 31 + 7) % 4096;
    framer.Feed(piece);
    while (true) {
      const CommandFramer::Next next = framer.Take(line);
      if (next == CommandFramer::Next::kNone) break;
      if (next == CommandFramer::Next::kTooLong) continue;
      if (line.size() > kMaxCommandBytes || line.find('\n') != std::string::npos) std::abort();
      const auto command = ParseCommand(line);
      if (command.ok() && command->kind == CommandKind::kSaveMap && command->argument.empty()) {
        std::abort();
      }
    }
    if (!framer.idle() || framer.buffered_bytes() > kMaxCommandBytes) std::abort();
  }
  const auto reply = ParseReplyLine(text);
  if (reply.ok() && reply->word.empty()) std::abort();
  const auto pose = ParsePoseLine(text);
  if (pose.ok()) {
    const auto again = ParsePoseLine(FormatPoseLine(*pose));
    if (!again.ok() || again->kind != pose->kind || again->sequence != pose->sequence ||
        again->stamp_ns != pose->stamp_ns || again->quality != pose->quality) {
      std::abort();
    }
  }
  if (EscapeValue(text).find_first_of(" \n=") != std::string::npos) std::abort();
  return 0;
}
