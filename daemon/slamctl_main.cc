// doa-slamctl: talks to a running doa-slamd over its control socket (protocol in
// daemon/README.md).
//   doa-slamctl [--socket PATH] pose | status | save-map PATH | watch [N]
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/control_client.h"
#include "daemon/control_protocol.h"

namespace {

constexpr const char* kDefaultSocket = "/run/doa-slamd/doa-slamd.sock";
constexpr int kReplyTimeoutMs = 3000;
constexpr int kSaveTimeoutMs = 60000;  // rendering and writing a large map takes a while

int Usage(FILE* out) {
  std::fprintf(out,
               "Usage: doa-slamctl [--socket PATH] COMMAND\n"
               "  pose            the latest pose (map frame): kind, stamp, x, y, yaw, quality\n"
               "  status          health: input rates and ages, drops, errors, factor a, Neff\n"
               "  save-map PATH   the daemon writes PATH.pgm + PATH.yaml (atomically)\n"
               "  watch [N]       stream poses (scan rate and odometry rate), N lines or forever\n"
               "  --socket PATH   default %s\n",
               kDefaultSocket);
  return out == stdout ? 0 : 2;
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "doa-slamctl: %s\n", message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using doa::daemon::ControlClient;
  std::string socket_path = kDefaultSocket;
  std::vector<std::string> words;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") return Usage(stdout);
    if (arg == "--socket") {
      if (i + 1 >= argc) return Usage(stderr);
      socket_path = argv[++i];
    } else {
      words.emplace_back(arg);
    }
  }
  if (words.empty()) return Usage(stderr);
  const std::string& command = words[0];

  auto client = ControlClient::Connect(socket_path);
  if (!client.ok()) return Fail(client.error().message);

  if (command == "pose" && words.size() == 1) {
    auto reply = client->Request("pose", kReplyTimeoutMs);
    if (!reply.ok()) return Fail(reply.error().message);
    std::printf("%s\n", reply->c_str());
    return reply->rfind("pose ", 0) == 0 ? 0 : 1;
  }
  if (command == "status" && words.size() == 1) {
    auto reply = client->Request("status", kReplyTimeoutMs);
    if (!reply.ok()) return Fail(reply.error().message);
    auto parsed = doa::daemon::ParseReplyLine(*reply);
    if (!parsed.ok() || parsed->word != "status") return Fail("unexpected reply: " + *reply);
    // One field a line, in the daemon's order, so that grep and humans both manage.
    std::string_view rest(*reply);
    rest.remove_prefix(std::min(rest.size(), std::string_view("status ").size()));
    while (!rest.empty()) {
      const std::size_t space = rest.find(' ');
      std::printf("%.*s\n", static_cast<int>(rest.substr(0, space).size()), rest.data());
      rest = space == std::string_view::npos ? std::string_view() : rest.substr(space + 1);
    }
    return 0;
  }
  if (command == "save-map" && words.size() == 2) {
    // A name relative to the daemon's state directory (or an absolute path inside it): the
    // daemon writes nowhere else.
    auto reply = client->Request("save-map " + words[1], kSaveTimeoutMs);
    if (!reply.ok()) return Fail(reply.error().message);
    std::printf("%s\n", reply->c_str());
    return reply->rfind("ok ", 0) == 0 ? 0 : 1;
  }
  if (command == "watch" && words.size() <= 2) {
    long count = words.size() == 2 ? std::strtol(words[1].c_str(), nullptr, 10) : 0;
    auto ack = client->Request("subscribe", kReplyTimeoutMs);
    if (!ack.ok()) return Fail(ack.error().message);
    for (long printed = 0; count <= 0 || printed < count; ++printed) {
      auto line = client->ReadLine(10 * kReplyTimeoutMs);
      if (!line.ok()) return Fail(line.error().message);
      std::printf("%s\n", line->c_str());
      std::fflush(stdout);
    }
    return 0;
  }
  return Usage(stderr);
}
