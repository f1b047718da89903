#include "daemon/stop_signals.h"

#include <gtest/gtest.h>
#include <poll.h>

#include <csignal>

namespace doa::daemon {
namespace {

bool Readable(int fd) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, 0) == 1;
}

TEST(StopSignals, SigtermRequestsStopAndWakesThePoller) {
  Result<StopSignals*> signals = StopSignals::Install();
  ASSERT_TRUE(signals.ok()) << signals.error().message;
  StopSignals& stop = **signals;
  EXPECT_FALSE(stop.stop_requested());
  EXPECT_FALSE(Readable(stop.wake_fd()));
  ASSERT_EQ(std::raise(SIGTERM), 0);
  EXPECT_TRUE(stop.stop_requested());
  EXPECT_EQ(stop.signal_number(), SIGTERM);
  EXPECT_TRUE(Readable(stop.wake_fd()));
  stop.DrainWakeFd();
  EXPECT_FALSE(Readable(stop.wake_fd()));
  // A second signal keeps the first one's number.
  ASSERT_EQ(std::raise(SIGINT), 0);
  EXPECT_EQ(stop.signal_number(), SIGTERM);
  // SIGPIPE is ignored rather than fatal.
  ASSERT_EQ(std::raise(SIGPIPE), 0);
  StopSignals::Uninstall();
}

TEST(StopSignals, RequestStopWithoutASignal) {
  Result<StopSignals*> signals = StopSignals::Install();
  ASSERT_TRUE(signals.ok());
  EXPECT_FALSE((*signals)->stop_requested());
  (*signals)->RequestStop();
  EXPECT_TRUE((*signals)->stop_requested());
  EXPECT_EQ((*signals)->signal_number(), 0);
  EXPECT_TRUE(Readable((*signals)->wake_fd()));
  StopSignals::Uninstall();
}

}  // namespace
}  // namespace doa::daemon
