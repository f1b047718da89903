// doa-slamctl: talks to a running doa-slamd over its control socket (protocol in
// daemon/README.md).
//   doa-slamctl [--socket PATH] pose | status | save-map PATH | watch [N]
#include <algorithm>
#include <cstdio>
#include <string>
#include <string_view>

#include "common/command_line.h"
#include "daemon/control_client.h"
#include "daemon/control_protocol.h"

namespace {

using doa::daemon::ControlClient;

constexpr const char* kDefaultSocket = "/run/doa-slamd/doa-slamd.sock";
constexpr int kReplyTimeoutMs = 3000;
constexpr int kSaveTimeoutMs = 60000;  // rendering and writing a large map takes a while

int Fail(const std::string& message) {
  std::fprintf(stderr, "doa-slamctl: %s\n", message.c_str());
  return 1;
}

int Pose(ControlClient& client) {
  auto reply = client.Request("pose", kReplyTimeoutMs);
  if (!reply.ok()) return Fail(reply.error().message);
  std::printf("%s\n", reply->c_str());
  return reply->rfind("pose ", 0) == 0 ? 0 : 1;
}

int Status(ControlClient& client) {
  auto reply = client.Request("status", kReplyTimeoutMs);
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

// A name relative to the daemon's state directory (or an absolute path inside it): the daemon
// writes nowhere else.
int SaveMap(ControlClient& client, const std::string& path) {
  auto reply = client.Request("save-map " + path, kSaveTimeoutMs);
  if (!reply.ok()) return Fail(reply.error().message);
  std::printf("%s\n", reply->c_str());
  return reply->rfind("ok ", 0) == 0 ? 0 : 1;
}

int Watch(ControlClient& client, long count) {
  auto ack = client.Request("subscribe", kReplyTimeoutMs);
  if (!ack.ok()) return Fail(ack.error().message);
  for (long printed = 0; count <= 0 || printed < count; ++printed) {
    auto line = client.ReadLine(10 * kReplyTimeoutMs);
    if (!line.ok()) return Fail(line.error().message);
    std::printf("%s\n", line->c_str());
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string socket_path = kDefaultSocket;
  CLI::App app{
      "Talks to a running doa-slamd over its control socket (protocol in "
      "daemon/README.md).",
      "doa-slamctl"};
  doa::cli::SetUsage(app, {"doa-slamctl [--socket PATH] pose|status|save-map PATH|watch [N]"});
  app.require_subcommand(1);
  app.add_option("--socket", socket_path, "the daemon's control socket")
      ->capture_default_str()
      ->type_name("PATH");
  CLI::App* pose =
      app.add_subcommand("pose", "the latest pose (map frame): kind, stamp, x, y, yaw, quality");
  CLI::App* status =
      app.add_subcommand("status", "health: input rates and ages, drops, errors, factor a, Neff");
  std::string map_path;
  CLI::App* save_map = app.add_subcommand(
      "save-map", "the daemon writes PATH.pgm + PATH.yaml (atomically) in its state directory");
  save_map->add_option("PATH", map_path, "relative to the daemon's state directory, or inside it")
      ->required();
  long count = 0;
  CLI::App* watch =
      app.add_subcommand("watch", "stream poses (scan rate and odometry rate), N lines or forever");
  watch->add_option("N", count, "lines to print (default: forever)");
  // --socket may come after the command too.
  for (CLI::App* command : {pose, status, save_map, watch}) command->fallthrough();
  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;

  auto client = ControlClient::Connect(socket_path);
  if (!client.ok()) return Fail(client.error().message);
  return doa::cli::RunGiven({{pose, [&] { return Pose(*client); }},
                             {status, [&] { return Status(*client); }},
                             {save_map, [&] { return SaveMap(*client, map_path); }},
                             {watch, [&] { return Watch(*client, count); }}});
}
