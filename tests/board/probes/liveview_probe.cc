// doa-board-liveview-probe: a Foxglove WebSocket client small enough for the emulated board's
// initramfs (the HIL stage's --liveview run, tests/board/README.md): connects to doa-slamd's
// live view, subscribes to every advertised channel and reads everything until SIGTERM or
// --seconds, answering pings. Prints one line for the host:
//   DOA-BOARD liveview-probe result=pass messages=N bytes=N channels=7 per_topic=/map:3,...
// It is test tooling for the board (the daemon's server is websocketpp); the real-client tests
// are tests/node/.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "common/command_line.h"

namespace {

volatile sig_atomic_t g_stop = 0;

bool WriteAll(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// A masked client frame.
std::string ClientFrame(unsigned char opcode, const std::string& payload) {
  std::string frame(1, static_cast<char>(0x80 | opcode));
  const unsigned char mask[4] = {0x12, 0x34, 0x56, 0x78};
  if (payload.size() < 126) {
    frame.push_back(static_cast<char>(0x80 | payload.size()));
  } else {
    frame.push_back(static_cast<char>(0x80 | 126));
    frame.push_back(static_cast<char>((payload.size() >> 8) & 0xFF));
    frame.push_back(static_cast<char>(payload.size() & 0xFF));
  }
  frame.append(reinterpret_cast<const char*>(mask), 4);
  for (std::size_t i = 0; i < payload.size(); ++i) {
    frame.push_back(static_cast<char>(payload[i] ^ static_cast<char>(mask[i % 4])));
  }
  return frame;
}

int Fail(const std::string& message) {
  std::printf("DOA-BOARD liveview-probe result=fail error=\"%s\"\n", message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  int port = 8765;
  double seconds = 1e9;
  CLI::App app{
      "A Foxglove WebSocket client for the guest: subscribes to every channel of the "
      "daemon's live view and counts what arrives until SIGTERM or --seconds.",
      "doa-board-liveview-probe"};
  app.add_option("--port", port, "the live view's port on 127.0.0.1")->capture_default_str();
  app.add_option("--seconds", seconds, "stop after this long (default: at SIGTERM)")
      ->check(CLI::PositiveNumber);
  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;
  ::signal(SIGTERM, [](int) { g_stop = 1; });
  ::signal(SIGPIPE, SIG_IGN);
  int fd = -1;
  for (int attempt = 0; attempt < 600 && fd < 0 && g_stop == 0; ++attempt) {
    fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      ::close(fd);
      fd = -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  if (fd < 0) return Fail("cannot connect to 127.0.0.1:" + std::to_string(port));
  if (!WriteAll(fd,
                "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: "
                "Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.websocket.v1"
                "\r\n\r\n")) {
    return Fail("cannot send the handshake");
  }
  std::string buffer;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  bool upgraded = false;
  std::map<std::uint32_t, std::string> topics;  // subscription id = channel id
  std::map<std::string, std::uint64_t> counts;
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  while (g_stop == 0 && std::chrono::steady_clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char chunk[65536];
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n <= 0) break;
    buffer.append(chunk, static_cast<std::size_t>(n));
    if (!upgraded) {
      const std::size_t end = buffer.find("\r\n\r\n");
      if (end == std::string::npos) continue;
      if (buffer.rfind("HTTP/1.1 101", 0) != 0) return Fail("handshake refused");
      upgraded = true;
      buffer.erase(0, end + 4);
    }
    for (;;) {  // whole frames in the buffer
      if (buffer.size() < 2) break;
      const auto b0 = static_cast<unsigned char>(buffer[0]);
      const auto b1 = static_cast<unsigned char>(buffer[1]);
      std::size_t header = 2;
      std::uint64_t length = b1 & 0x7F;
      if (length == 126) {
        if (buffer.size() < 4) break;
        length = (static_cast<std::uint64_t>(static_cast<unsigned char>(buffer[2])) << 8) |
                 static_cast<unsigned char>(buffer[3]);
        header = 4;
      } else if (length == 127) {
        if (buffer.size() < 10) break;
        length = 0;
        for (int i = 0; i < 8; ++i) {
          length =
              (length << 8) | static_cast<unsigned char>(buffer[2 + static_cast<std::size_t>(i)]);
        }
        header = 10;
      }
      if (buffer.size() < header + length) break;
      const std::string payload = buffer.substr(header, static_cast<std::size_t>(length));
      buffer.erase(0, header + static_cast<std::size_t>(length));
      const unsigned opcode = b0 & 0x0F;
      if (opcode == 0x8) {
        g_stop = 1;
        break;
      }
      if (opcode == 0x9) {
        (void)WriteAll(fd, ClientFrame(0xA, payload));
      } else if (opcode == 0x1) {
        const nlohmann::json message = nlohmann::json::parse(payload, nullptr, false);
        if (message.is_object() && message.value("op", "") == "advertise") {
          nlohmann::json subscriptions = nlohmann::json::array();
          for (const auto& channel : message["channels"]) {
            const auto id = channel["id"].get<std::uint32_t>();
            topics[id] = channel["topic"].get<std::string>();
            subscriptions.push_back({{"id", id}, {"channelId", id}});
          }
          (void)WriteAll(
              fd,
              ClientFrame(
                  0x1,
                  nlohmann::json{{"op", "subscribe"}, {"subscriptions", subscriptions}}.dump()));
        }
      } else if (opcode == 0x2 && payload.size() >= 13 && payload[0] == 0x01) {
        std::uint32_t subscription = 0;
        std::memcpy(&subscription, payload.data() + 1, 4);
        ++counts[topics[subscription]];
        ++messages;
        bytes += payload.size();
      }
    }
  }
  ::close(fd);
  std::string per_topic;
  for (const auto& [topic, count] : counts) {
    per_topic += (per_topic.empty() ? "" : ",") + topic + ":" + std::to_string(count);
  }
  std::printf(
      "DOA-BOARD liveview-probe result=%s messages=%llu bytes=%llu channels=%zu per_topic=%s\n",
      messages > 0 && counts.size() == topics.size() ? "pass" : "fail",
      static_cast<unsigned long long>(messages), static_cast<unsigned long long>(bytes),
      topics.size(), per_topic.c_str());
  return 0;
}
