// The live view without a browser: the Foxglove protocol's messages and a client's bad
// requests (ClientSession), the map as a foxglove.Grid (values, rows, downsampling), the scan
// binning, the [liveview] and [record] tables, and the server itself on a free port with raw
// TCP clients: the HTTP status page, a handshake without the subprotocol, too many clients, a
// malformed frame and an oversized message (each closes only that connection, counted).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "common/monotonic_clock.h"
#include "daemon/config.h"
#include "daemon/liveview/foxglove_protocol.h"
#include "daemon/liveview/grid_message.h"
#include "daemon/liveview/live_view.h"
#include "mcap/foxglove_json.h"

namespace doa::daemon {
namespace {

using liveview::ClientSession;
using nlohmann::json;

std::string Joined(const ClientSession::Reply& reply) {
  std::string text;
  for (const std::string& status : reply.status_json)
    text += json::parse(status)["message"].get<std::string>() + "|";
  return text;
}

TEST(FoxgloveProtocol, ServerMessages) {
  const json info = json::parse(liveview::ServerInfoJson("doa-slamd", "42"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_TRUE(info["capabilities"].empty());
  liveview::ChannelInfo channel{3, "/pose", "foxglove.PoseInFrame", "{}"};
  const json advertise = json::parse(liveview::AdvertiseJson(std::span(&channel, 1)));
  EXPECT_EQ(advertise["channels"][0]["id"], 3);
  EXPECT_EQ(advertise["channels"][0]["schemaEncoding"], "jsonschema");
  const std::string frame = liveview::MessageDataFrame(0x01020304, 0x1122334455667788ULL, "{}");
  ASSERT_EQ(frame.size(), 15U);
  EXPECT_EQ(frame[0], '\x01');
  EXPECT_EQ(frame.substr(1, 4), std::string("\x04\x03\x02\x01", 4));
  EXPECT_EQ(frame.substr(5, 8), std::string("\x88\x77\x66\x55\x44\x33\x22\x11", 8));
  EXPECT_EQ(frame.substr(13), "{}");
}

TEST(FoxgloveProtocol, SubscribeAndUnsubscribe) {
  ClientSession session({1, 2, 3});
  ClientSession::Reply reply = session.HandleText(
      R"({"op":"subscribe","subscriptions":[{"id":10,"channelId":1},{"id":11,"channelId":3}]})");
  EXPECT_TRUE(reply.status_json.empty()) << Joined(reply);
  EXPECT_EQ(reply.subscribed, (std::vector<std::uint32_t>{1, 3}));
  EXPECT_EQ(session.SubscriptionFor(3), std::optional<std::uint32_t>(11));
  EXPECT_FALSE(session.SubscriptionFor(2).has_value());
  reply = session.HandleText(R"({"op":"unsubscribe","subscriptionIds":[10]})");
  EXPECT_TRUE(reply.status_json.empty());
  EXPECT_FALSE(session.SubscriptionFor(1).has_value());
  EXPECT_EQ(session.bad_requests(), 0U);
}

TEST(FoxgloveProtocol, BadRequestsGetAnErrorAndChangeNothing) {
  ClientSession session({1, 2});
  const std::pair<std::string, std::string> cases[] = {
      {"not json at all", "not valid JSON"},
      {"[1,2]", "not a JSON object"},
      {R"({"no":"op"})", "no string field \"op\""},
      {R"({"op":7})", "no string field \"op\""},
      {R"({"op":"bogus"})", "unknown op \"bogus\""},
      {R"({"op":"setParameters","parameters":[]})", "needs the parameters capability"},
      {R"({"op":"advertise","channels":[]})", "needs the clientPublish capability"},
      {R"({"op":"fetchAsset","uri":"x","requestId":1})", "needs the assets capability"},
      {R"({"op":"subscribe"})", "\"subscriptions\" must be an array"},
      {R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99}]})",
       "channel 99 is not advertised"},
      {R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})", "integer \"id\""},
      {R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})", "integer \"id\""},
      {R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})", "integer \"id\""},
      {R"({"op":"subscribe","subscriptions":[7]})", "integer \"id\""},
      {R"({"op":"unsubscribe","subscriptionIds":"x"})", "must be an array"},
      {R"({"op":"unsubscribe","subscriptionIds":[5]})", "no subscription 5"},
      {std::string(64, '['), "not valid JSON"},
  };
  std::uint64_t expected_bad = 0;
  for (const auto& [text, error] : cases) {
    const ClientSession::Reply reply = session.HandleText(text);
    ++expected_bad;
    ASSERT_EQ(reply.status_json.size(), 1U) << text;
    EXPECT_NE(Joined(reply).find(error), std::string::npos) << text << " -> " << Joined(reply);
    EXPECT_TRUE(reply.subscribed.empty());
  }
  EXPECT_EQ(session.bad_requests(), expected_bad);
  EXPECT_EQ(session.subscription_count(), 0U);
  // Reused id, second subscription of one channel.
  (void)session.HandleText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  EXPECT_NE(
      Joined(session.HandleText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2}]})"))
          .find("already in use"),
      std::string::npos);
  EXPECT_NE(
      Joined(session.HandleText(R"({"op":"subscribe","subscriptions":[{"id":2,"channelId":1}]})"))
          .find("already subscribed"),
      std::string::npos);
  EXPECT_NE(Joined(session.HandleBinary(std::string("\x02\x00", 2))).find("opcode 2"),
            std::string::npos);
  EXPECT_NE(Joined(session.HandleBinary("")).find("opcode -1"), std::string::npos);
  EXPECT_EQ(session.subscription_count(), 1U);
}

slam::MapImage TestImage(int width, int height) {
  slam::MapImage image;
  image.width = width;
  image.height = height;
  image.resolution_m = 0.05;
  image.origin_x_m = -1.0;
  image.origin_y_m = -2.0;
  image.pixels.assign(static_cast<std::size_t>(width * height), slam::kPixelUnknown);
  return image;
}

std::vector<std::int8_t> GridData(const json& grid) {
  // base64 decode.
  const std::string text = grid["data"].get<std::string>();
  std::vector<std::int8_t> out;
  std::uint32_t buffer = 0;
  int bits = 0;
  for (char c : text) {
    int value = -1;
    if (c >= 'A' && c <= 'Z') value = c - 'A';
    if (c >= 'a' && c <= 'z') value = c - 'a' + 26;
    if (c >= '0' && c <= '9') value = c - '0' + 52;
    if (c == '+') value = 62;
    if (c == '/') value = 63;
    if (value < 0) continue;
    buffer = (buffer << 6) | static_cast<std::uint32_t>(value);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::int8_t>((buffer >> bits) & 0xFF));
    }
  }
  return out;
}

TEST(GridMessage, RowsGoUpFromTheOriginInRosConvention) {
  slam::MapImage image = TestImage(3, 2);
  image.pixels[0] = slam::kPixelOccupied;  // top-left: grid row 1, column 0
  image.pixels[5] = slam::kPixelFree;      // bottom-right: grid row 0, column 2
  const liveview::GridMessage grid = liveview::GridJson(5'000'000'123, image, 1000);
  const json message = json::parse(grid.json);
  EXPECT_EQ(message["column_count"], 3);
  EXPECT_EQ(message["row_stride"], 3);
  EXPECT_DOUBLE_EQ(message["pose"]["position"]["y"].get<double>(), -2.0);
  EXPECT_EQ(message["timestamp"]["sec"], 5);
  EXPECT_EQ(message["timestamp"]["nsec"], 123);
  EXPECT_EQ(message["fields"][0]["type"], 2);  // INT8
  EXPECT_EQ(GridData(message), (std::vector<std::int8_t>{-1, -1, 0, 100, -1, -1}));
  EXPECT_EQ(grid.known_cells, 2);
}

TEST(GridMessage, LargeMapsAreMaxPooled) {
  slam::MapImage image = TestImage(1000, 600);
  image.pixels[static_cast<std::size_t>(599 * 1000 + 7)] = slam::kPixelOccupied;  // bottom row
  const liveview::GridMessage grid = liveview::GridJson(0, image, 100'000);
  EXPECT_EQ(grid.downsample, 3);  // 600 000 cells / 9 = 66 667 <= 100 000
  EXPECT_EQ(grid.width, 334);
  EXPECT_EQ(grid.height, 200);
  const json message = json::parse(grid.json);
  EXPECT_DOUBLE_EQ(message["cell_size"]["x"].get<double>(), 0.15);
  const std::vector<std::int8_t> data = GridData(message);
  ASSERT_EQ(data.size(), 334U * 200U);
  EXPECT_EQ(data[2], 100) << "the wall survives the pooling";
  EXPECT_EQ(grid.known_cells, 1);
}

TEST(FoxgloveJson, LaserScanBinsByBearing) {
  LaserScan scan;
  ASSERT_TRUE(scan.PushBeam(0.0F, 2.0F));
  ASSERT_TRUE(scan.PushBeam(static_cast<float>(M_PI / 2), 3.0F));
  ASSERT_TRUE(scan.PushBeam(0.001F, kNoReturnRange));
  const json message = json::parse(mcap::LaserScanJson(0, "map", {1.0, 2.0, 0.5}, scan, 8));
  const std::vector<double> ranges = message["ranges"].get<std::vector<double>>();
  ASSERT_EQ(ranges.size(), 8U);
  EXPECT_DOUBLE_EQ(ranges[4], 2.0);  // bin 4 of 8 from −π is bearing 0
  EXPECT_DOUBLE_EQ(ranges[6], 3.0);
  EXPECT_DOUBLE_EQ(ranges[0], 0.0);  // no return
  EXPECT_DOUBLE_EQ(message["start_angle"].get<double>(), -M_PI);
  EXPECT_NEAR(message["pose"]["orientation"]["z"].get<double>(), std::sin(0.25), 1e-12);
  EXPECT_FALSE(mcap::SchemaText("foxglove.LaserScan").empty());
  EXPECT_TRUE(mcap::SchemaText("foxglove.Nothing").empty());
}

TEST(LiveViewConfig, TablesAreCheckedLikeTheOthers) {
  Result<DaemonConfig> empty = ParseConfig("", "empty.toml");
  ASSERT_TRUE(empty.ok());
  EXPECT_FALSE(empty->liveview.enabled);
  EXPECT_FALSE(empty->record.enabled);
  EXPECT_EQ(empty->liveview.bind_address, "127.0.0.1");
  Result<DaemonConfig> good = ParseConfig(
      "[liveview]\nenabled = true\nport = 9000\n[record]\nenabled = true\nmax_file_mb = 8\n"
      "compression = \"none\"\n",
      "good.toml");
  ASSERT_TRUE(good.ok()) << good.error().message;
  EXPECT_EQ(good->liveview.port, 9000);
  EXPECT_EQ(good->record.max_file_mb, 8);
  const std::pair<const char*, const char*> bad[] = {
      {"[liveview]\nport = 70000\n", "bad.toml:2: liveview.port = 70000 is out of range"},
      {"[liveview]\nenable = true\n", "bad.toml:2: unknown key liveview.enable"},
      {"[record]\ncompression = \"lz4\"\n", "record.compression"},
      {"[record]\nmax_total_mb = 10\nmax_file_mb = 20\n", "max_total_mb: must be at least"},
      {"[record]\nfile_prefix = \"a/b\"\n", "record.file_prefix"},
  };
  for (const auto& [text, error] : bad) {
    Result<DaemonConfig> config = ParseConfig(text, "bad.toml");
    ASSERT_FALSE(config.ok()) << text;
    EXPECT_NE(config.error().message.find(error), std::string::npos) << config.error().message;
  }
}

// --- the server, with raw TCP clients ------------------------------------------------------------

int Connect(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Reads what arrives within `timeout`; `closed` tells whether the server closed the socket.
std::string ReadFor(int fd, std::chrono::milliseconds timeout, bool* closed = nullptr,
                    std::string_view until = {}) {
  std::string text;
  const std::int64_t deadline = MonotonicNowNs() + timeout.count() * 1'000'000;
  if (closed != nullptr) *closed = false;
  while (MonotonicNowNs() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    char buffer[65536];
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) {
      if (closed != nullptr) *closed = true;
      break;
    }
    text.append(buffer, static_cast<std::size_t>(n));
    if (!until.empty() && text.find(until) != std::string::npos) break;
  }
  return text;
}

void Send(int fd, const std::string& bytes) {
  ASSERT_EQ(::write(fd, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
}

std::string Handshake(bool subprotocol) {
  return std::string(
             "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
             "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
             "Sec-WebSocket-Version: 13\r\n") +
         (subprotocol ? "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n" : "") + "\r\n";
}

// A masked client text frame (payload < 126 bytes).
std::string TextFrame(const std::string& payload) {
  std::string frame = {'\x81', static_cast<char>(0x80 | payload.size()), 1, 2, 3, 4};
  for (std::size_t i = 0; i < payload.size(); ++i) {
    frame.push_back(static_cast<char>(payload[i] ^ static_cast<char>(1 + i % 4)));
  }
  return frame;
}

std::map<std::string, std::string> Fields(const std::string& status) {
  std::map<std::string, std::string> fields;
  std::size_t at = 0;
  while (at < status.size()) {
    const std::size_t space = status.find(' ', at + 1);
    const std::string item = status.substr(at, space - at);
    const std::size_t equals = item.find('=');
    if (equals != std::string::npos) {
      std::string key = item.substr(0, equals);
      while (!key.empty() && key.front() == ' ') key.erase(0, 1);
      fields[key] = item.substr(equals + 1);
    }
    if (space == std::string::npos) break;
    at = space;
  }
  return fields;
}

TEST(LiveViewServer, BadClientsLoseOnlyTheirOwnConnection) {
  LiveViewOptions options;
  options.config.enabled = true;
  options.config.port = 0;
  options.config.max_clients = 2;
  options.config.max_request_kb = 1;
  auto view = LiveView::Start(options);
  ASSERT_TRUE(view.ok()) << view.error().message;
  const std::uint16_t port = (*view)->port();
  ASSERT_NE(port, 0);

  // The status page over plain HTTP, and a 404.
  int http = Connect(port);
  Send(http, "GET / HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  const std::string page = ReadFor(http, std::chrono::seconds(3));
  ::close(http);
  EXPECT_NE(page.find("200"), std::string::npos);
  EXPECT_NE(page.find("status.js"), std::string::npos);
  http = Connect(port);
  Send(http, "GET /etc/passwd HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  EXPECT_NE(ReadFor(http, std::chrono::seconds(3)).find("404"), std::string::npos);
  ::close(http);

  // Without the subprotocol: refused.
  int plain = Connect(port);
  Send(plain, Handshake(false));
  EXPECT_NE(ReadFor(plain, std::chrono::seconds(3), nullptr, "\r\n\r\n").find("400"),
            std::string::npos);
  ::close(plain);

  // A good client gets serverInfo and advertise; a bad request gets a status error.
  const int good = Connect(port);
  Send(good, Handshake(true));
  std::string greeting = ReadFor(good, std::chrono::seconds(3), nullptr, "advertise");
  EXPECT_NE(greeting.find("101"), std::string::npos);
  EXPECT_NE(greeting.find("serverInfo"), std::string::npos);
  Send(good, TextFrame(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":77}]})"));
  EXPECT_NE(ReadFor(good, std::chrono::seconds(3), nullptr, "advertised").find("not advertised"),
            std::string::npos);

  // Second connection: a reserved opcode closes it; the good one stays.
  int broken = Connect(port);
  Send(broken, Handshake(true));
  (void)ReadFor(broken, std::chrono::seconds(3), nullptr, "advertise");
  Send(broken, std::string("\x83\x80\x01\x02\x03\x04", 6));
  bool closed = false;
  (void)ReadFor(broken, std::chrono::seconds(3), &closed);
  EXPECT_TRUE(closed) << "a malformed frame closes the connection";
  ::close(broken);

  // An oversized message (over max_request_kb) closes its connection too.
  int big = Connect(port);
  Send(big, Handshake(true));
  (void)ReadFor(big, std::chrono::seconds(3), nullptr, "advertise");
  std::string frame = {'\x81', static_cast<char>(0x80 | 126), 0x10, 0x00, 1, 2, 3, 4};
  frame.append(4096, 'x');
  Send(big, frame);
  (void)ReadFor(big, std::chrono::seconds(3), &closed);
  EXPECT_TRUE(closed) << "an oversized message closes the connection";
  ::close(big);

  // Two clients at most: a third is refused while two are open.
  const int second = Connect(port);
  Send(second, Handshake(true));
  (void)ReadFor(second, std::chrono::seconds(3), nullptr, "advertise");
  const int third = Connect(port);
  Send(third, Handshake(true));
  EXPECT_NE(ReadFor(third, std::chrono::seconds(3), nullptr, "\r\n\r\n").find("503"),
            std::string::npos);
  ::close(third);

  // The good client still works.
  Send(good, TextFrame(R"({"op":"bogus"})"));
  EXPECT_NE(ReadFor(good, std::chrono::seconds(3), nullptr, "bogus").find("unknown op"),
            std::string::npos);
  const std::map<std::string, std::string> fields = Fields((*view)->StatusFields());
  EXPECT_EQ(fields.at("liveview_clients"), "2");
  EXPECT_EQ(fields.at("liveview_bad_requests"), "2");
  EXPECT_EQ(fields.at("liveview_protocol_errors"), "2");
  EXPECT_GE(std::stoi(fields.at("liveview_rejected")), 2);
  ::close(good);
  ::close(second);
  (*view)->Stop();
}

}  // namespace
}  // namespace doa::daemon
