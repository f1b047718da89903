#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>

#include "daemon/control_client.h"
#include "daemon/control_server.h"
#include "temp_dir.h"

namespace doa::daemon {
namespace {

constexpr int kTimeoutMs = 5000;

class FakeHandler : public ControlServer::Handler {
 public:
  std::string PoseReply() override { return "pose kind=scan seq=1"; }
  std::string StatusReply() override { return "status state=running"; }
  std::optional<std::string> SaveMap(ControlServer::ClientId client,
                                     const std::string& path) override {
    pending_client = client;
    pending_path = path;
    return std::nullopt;
  }
  std::atomic<ControlServer::ClientId> pending_client{0};
  std::string pending_path;
};

// Runs the server's poll loop on its own thread (the server is single-threaded, like the I/O
// thread that owns it in the daemon); broadcasts when asked; replies to save-map later.
class ServerThread {
 public:
  explicit ServerThread(std::unique_ptr<ControlServer> server)
      : server_(std::move(server)), thread_([this] { Run(); }) {}
  ~ServerThread() {
    stop_.store(true);
    thread_.join();
  }
  FakeHandler handler;
  std::atomic<bool> broadcast{false};

 private:
  void Run() {
    while (!stop_.load()) {
      server_->Poll(5, -1, handler);
      if (const auto client = handler.pending_client.exchange(0); client != 0) {
        server_->Reply(client, "ok saved=" + handler.pending_path);
      }
      for (int i = 0; i < 200 && broadcast.load(); ++i) {
        server_->Broadcast("pose kind=odometry seq=2");
      }
      const std::lock_guard<std::mutex> lock(mutex_);
      stats_ = server_->stats();
      buffered_max_ = std::max(buffered_max_, server_->buffered_bytes());
    }
  }

 public:
  ControlStats stats() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return stats_;
  }
  std::size_t buffered_max() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return buffered_max_;
  }

 private:
  std::mutex mutex_;
  ControlStats stats_;
  std::size_t buffered_max_ = 0;
  std::unique_ptr<ControlServer> server_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(ControlSocket, AnswersCommandsAndStreams) {
  testing::TempDir dir;
  const std::string path = dir.File("doa-slamd.sock");
  auto server = ControlServer::Listen(path, 0660, 4);
  ASSERT_TRUE(server.ok()) << server.error().message;
  ServerThread thread(std::move(*server));

  Result<ControlClient> client = ControlClient::Connect(path);
  ASSERT_TRUE(client.ok()) << client.error().message;
  Result<std::string> pose = client->Request("pose", kTimeoutMs);
  ASSERT_TRUE(pose.ok()) << pose.error().message;
  EXPECT_EQ(*pose, "pose kind=scan seq=1");
  Result<std::string> status = client->Request("status", kTimeoutMs);
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(*status, "status state=running");
  Result<std::string> unknown = client->Request("jump", kTimeoutMs);
  ASSERT_TRUE(unknown.ok());
  EXPECT_EQ(unknown->rfind("error unknown command", 0), 0U) << *unknown;
  Result<std::string> saved = client->Request("save-map /tmp/x", kTimeoutMs);
  ASSERT_TRUE(saved.ok()) << saved.error().message;
  EXPECT_EQ(*saved, "ok saved=/tmp/x");

  Result<ControlClient> subscriber = ControlClient::Connect(path);
  ASSERT_TRUE(subscriber.ok());
  Result<std::string> ack = subscriber->Request("subscribe", kTimeoutMs);
  ASSERT_TRUE(ack.ok());
  EXPECT_EQ(*ack, "ok subscribed");
  thread.broadcast.store(true);
  for (int i = 0; i < 3; ++i) {
    Result<std::string> line = subscriber->ReadLine(kTimeoutMs);
    ASSERT_TRUE(line.ok()) << line.error().message;
    EXPECT_EQ(*line, "pose kind=odometry seq=2");
  }
}

TEST(ControlSocket, RefusesClientsBeyondTheLimit) {
  testing::TempDir dir;
  const std::string path = dir.File("s.sock");
  auto server = ControlServer::Listen(path, 0600, 1);
  ASSERT_TRUE(server.ok());
  ServerThread thread(std::move(*server));
  Result<ControlClient> first = ControlClient::Connect(path);
  ASSERT_TRUE(first.ok());
  ASSERT_TRUE(first->Request("pose", kTimeoutMs).ok());  // accepted
  Result<ControlClient> second = ControlClient::Connect(path);
  ASSERT_TRUE(second.ok());
  Result<std::string> refused = second->ReadLine(kTimeoutMs);
  ASSERT_TRUE(refused.ok());
  EXPECT_EQ(*refused, "error too many clients");
}

TEST(ControlSocket, ReplacesAStaleSocketButNotAFile) {
  testing::TempDir dir;
  const std::string path = dir.File("s.sock");
  {
    // What a killed daemon leaves: a bound socket file nobody listens on.
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::snprintf(address.sun_path, sizeof address.sun_path, "%s", path.c_str());
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
    ::close(fd);
  }
  auto again = ControlServer::Listen(path, 0600, 1);
  EXPECT_TRUE(again.ok()) << again.error().message;

  const std::string file = dir.File("not-a-socket");
  std::ofstream(file) << "keep me";
  auto refused = ControlServer::Listen(file, 0600, 1);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("not a socket"), std::string::npos);
}

// A raw client: connects, sends without ever reading.
int ConnectRaw(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::snprintf(address.sun_path, sizeof address.sun_path, "%s", path.c_str());
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Sends `line` over and over for up to `seconds` without reading a byte; returns true once the
// server has closed the connection (EPIPE / ECONNRESET), false if it never did.
bool FloodUntilClosed(int fd, const std::string& line, double seconds, std::size_t* sent_out) {
  std::string burst;
  for (int i = 0; i < 256; ++i) burst += line;
  std::size_t sent = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    if ((p.revents & (POLLERR | POLLHUP)) != 0) break;
    const ssize_t n = ::send(fd, burst.data(), burst.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
    if (n < 0) break;
    sent += static_cast<std::size_t>(n);
  }
  if (sent_out != nullptr) *sent_out = sent;
  // Closed by the server: reading drains what it had sent, then EOF or ECONNRESET.
  char chunk[65536];
  const auto read_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < read_deadline) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) return false;  // no EOF within 50 ms of silence: still open
    const ssize_t n = ::recv(fd, chunk, sizeof chunk, MSG_DONTWAIT);
    if (n == 0 || (n < 0 && errno == ECONNRESET)) return true;
    if (n < 0 && errno != EAGAIN && errno != EINTR) return true;
  }
  return false;
}

// Issue 23 item 2: `status` sent on and on by a client that never reads. Unbounded, the reply
// queue grew the daemon by a gigabyte in seconds; bounded, the client is disconnected and the
// server's buffers stay small.
TEST(ControlSocket, AClientThatNeverReadsIsDisconnected) {
  testing::TempDir dir;
  const std::string path = dir.File("s.sock");
  auto server = ControlServer::Listen(path, 0600, 4);
  ASSERT_TRUE(server.ok());
  ServerThread thread(std::move(*server));
  const int fd = ConnectRaw(path);
  ASSERT_GE(fd, 0);
  std::size_t sent = 0;
  EXPECT_TRUE(FloodUntilClosed(fd, "status\n", 10.0, &sent))
      << "still connected after " << sent << " bytes of commands whose replies were never read";
  ::close(fd);
  // The others are still served.
  Result<ControlClient> other = ControlClient::Connect(path);
  ASSERT_TRUE(other.ok());
  EXPECT_TRUE(other->Request("pose", kTimeoutMs).ok());
}

// A subscriber that never reads loses stream lines (counted); the server never holds more than
// its bound for it.
TEST(ControlSocket, AStalledSubscriberLosesStreamLinesNotTheServersMemory) {
  testing::TempDir dir;
  const std::string path = dir.File("s.sock");
  ControlLimits limits;
  limits.max_output_bytes = 8192;
  auto server = ControlServer::Listen(path, 0600, limits);
  ASSERT_TRUE(server.ok());
  ServerThread thread(std::move(*server));
  const int fd = ConnectRaw(path);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::send(fd, "subscribe\n", 10, MSG_NOSIGNAL), 10);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  thread.broadcast.store(true);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  thread.broadcast.store(false);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const ControlStats stats = thread.stats();
  EXPECT_GT(stats.stream_lines_dropped, 1000U);
  EXPECT_LE(thread.buffered_max(), limits.max_output_bytes);
  EXPECT_EQ(stats.closed_slow, 0U) << "a slow subscriber loses lines, it is not disconnected";
  ::close(fd);
}

// A command line longer than the limit is refused even when the buffer also holds a newline
// (the old check only looked while no newline was buffered).
TEST(ControlSocket, ALongLineIsRefusedWhateverFollowsIt) {
  testing::TempDir dir;
  const std::string path = dir.File("s.sock");
  auto server = ControlServer::Listen(path, 0600, 4);
  ASSERT_TRUE(server.ok());
  ServerThread thread(std::move(*server));
  Result<ControlClient> client = ControlClient::Connect(path);
  ASSERT_TRUE(client.ok());
  // One send: a short command, then a 4000-byte one; both newlines arrive in the same read.
  Result<std::string> help =
      client->Request("help\nsave-map " + std::string(4000, 'x'), kTimeoutMs);
  ASSERT_TRUE(help.ok()) << help.error().message;
  EXPECT_EQ(help->rfind("ok commands=", 0), 0U) << *help;
  Result<std::string> reply = client->ReadLine(kTimeoutMs);
  ASSERT_TRUE(reply.ok()) << reply.error().message;
  EXPECT_EQ(*reply, "error command line too long");
}

TEST(ControlSocket, ClientReportsAMissingDaemon) {
  testing::TempDir dir;
  Result<ControlClient> client = ControlClient::Connect(dir.File("none.sock"));
  ASSERT_FALSE(client.ok());
  EXPECT_NE(client.error().message.find("is doa-slamd running?"), std::string::npos);
}

}  // namespace
}  // namespace doa::daemon
