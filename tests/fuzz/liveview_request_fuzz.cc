// libFuzzer target: arbitrary client messages (text and binary) through the Foxglove protocol
// session of the live view, one session across inputs split at NUL bytes so that state carries
// over. Every message gets at most a few status replies; subscriptions stay within the
// advertised channels.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "daemon/liveview/foxglove_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  doa::liveview::ClientSession session({1, 2, 3, 4, 5, 6, 7});
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  while (!rest.empty()) {
    const std::size_t end = rest.find('\0');
    const std::string_view message = rest.substr(0, end);
    const auto reply =
        (message.size() % 7 == 3) ? session.HandleBinary(message) : session.HandleText(message);
    for (std::uint32_t channel : reply.subscribed) {
      if (channel < 1 || channel > 7) std::abort();
    }
    if (session.subscription_count() > 7) std::abort();
    if (end == std::string_view::npos) break;
    rest.remove_prefix(end + 1);
  }
  return 0;
}
