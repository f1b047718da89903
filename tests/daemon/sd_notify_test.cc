#include "daemon/sd_notify.h"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>

#include "temp_dir.h"

namespace doa::daemon {
namespace {

// The receiving end systemd would hold: a datagram socket bound to `name` ('@' = abstract).
class NotifyReceiver {
 public:
  explicit NotifyReceiver(const std::string& name) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::memcpy(address.sun_path, name.data(), name.size());
    if (name[0] == '@') address.sun_path[0] = '\0';
    const auto length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size());
    bound_ = ::bind(fd_, reinterpret_cast<const sockaddr*>(&address), length) == 0;
  }
  ~NotifyReceiver() { ::close(fd_); }
  bool bound() const { return bound_; }
  std::string Receive() {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 5000) != 1) return "<timeout>";
    char buffer[512];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    return n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : "<error>";
  }

 private:
  int fd_ = -1;
  bool bound_ = false;
};

TEST(SdNotify, SendsReadyStatusAndWatchdog) {
  testing::TempDir dir;
  const std::string path = dir.File("notify");
  NotifyReceiver receiver(path);
  ASSERT_TRUE(receiver.bound());
  SystemdNotifier notifier(path, 2'000'000);
  ASSERT_TRUE(notifier.enabled());
  ASSERT_TRUE(notifier.Ready("tracking\nsecond line").ok());
  EXPECT_EQ(receiver.Receive(), "READY=1\nSTATUS=tracking second line");
  ASSERT_TRUE(notifier.SetStatus("lidar silent").ok());
  EXPECT_EQ(receiver.Receive(), "STATUS=lidar silent");
  ASSERT_TRUE(notifier.Watchdog().ok());
  EXPECT_EQ(receiver.Receive(), "WATCHDOG=1");
  ASSERT_TRUE(notifier.Stopping("saving").ok());
  EXPECT_EQ(receiver.Receive(), "STOPPING=1\nSTATUS=saving");
}

TEST(SdNotify, AbstractNamespaceSocket) {
  const std::string name = "@doa-sd-notify-test-" + std::to_string(::getpid());
  NotifyReceiver receiver(name);
  ASSERT_TRUE(receiver.bound());
  SystemdNotifier notifier(name, 0);
  ASSERT_TRUE(notifier.Ready("up").ok());
  EXPECT_EQ(receiver.Receive(), "READY=1\nSTATUS=up");
  // No watchdog configured: nothing is sent.
  ASSERT_TRUE(notifier.Watchdog().ok());
  ASSERT_TRUE(notifier.SetStatus("after").ok());
  EXPECT_EQ(receiver.Receive(), "STATUS=after");
}

TEST(SdNotify, DisabledWithoutSocketAndReadsTheEnvironment) {
  SystemdNotifier none("", 0);
  EXPECT_FALSE(none.enabled());
  EXPECT_TRUE(none.Ready("x").ok());

  ::setenv("NOTIFY_SOCKET", "/run/systemd/notify", 1);
  ::setenv("WATCHDOG_USEC", "3000000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  SystemdNotifier mine = SystemdNotifier::FromEnvironment();
  EXPECT_TRUE(mine.enabled());
  EXPECT_EQ(mine.watchdog_interval_us(), 3'000'000);
  ::setenv("WATCHDOG_PID", "1", 1);  // meant for another process
  EXPECT_EQ(SystemdNotifier::FromEnvironment().watchdog_interval_us(), 0);
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
  EXPECT_FALSE(SystemdNotifier::FromEnvironment().enabled());
}

TEST(SdNotify, ReportsAnUnreachableSocket) {
  testing::TempDir dir;
  SystemdNotifier notifier(dir.File("nobody"), 0);
  const Status status = notifier.Ready("x");
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.error().message.find("nobody"), std::string::npos);
}

}  // namespace
}  // namespace doa::daemon
