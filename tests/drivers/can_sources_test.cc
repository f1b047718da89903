// CAN frame sources: the candump replay here, SocketCAN where the kernel has AF_CAN (the
// emulated board; natively these tests skip and say why).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <thread>
#include <vector>

#include "common/monotonic_clock.h"
#include "drivers/can_odom/agilex_frames.h"
#include "drivers/can_odom/agilex_protocol.h"
#include "drivers/can_odom/candump_frame_source.h"
#include "drivers/can_odom/socketcan_frame_source.h"
#include "drivers/can_odom/wheel_odometry.h"

namespace doa::can_odom {
namespace {

using namespace std::chrono_literals;

class CandumpFrameSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("odom_" + std::to_string(::getpid()) + "_" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".candump"))
                .string();
    // 1 s of a robot driving straight at 0.5 m/s: 0x311 and 0x221 at 50 Hz, 0x211 at 10 Hz.
    for (int i = 0; i <= 50; ++i) {
      const std::int64_t stamp = 1'700'000'000'000'000'000 + std::int64_t{i} * 20'000'000;
      const std::int32_t mm = 10 * i;
      frames_.push_back(agilex::EncodeWheelOdometers({mm, mm}, stamp));
      frames_.push_back(agilex::EncodeMotionState({500, 0, 0}, stamp + 1'000'000));
      if (i % 5 == 0) {
        agilex::SystemState state;
        state.rolling_counter = static_cast<std::uint8_t>(i / 5);
        frames_.push_back(agilex::EncodeSystemState(state, stamp + 2'000'000));
      }
    }
    ASSERT_TRUE(WriteCandumpFile(path_, frames_).ok());
  }
  void TearDown() override { std::filesystem::remove(path_); }

  std::string path_;
  std::vector<CanFrame> frames_;
};

TEST_F(CandumpFrameSourceTest, ReplaysEveryFrameIntoTheIntegrator) {
  auto source = CandumpFrameSource::Open(path_);
  ASSERT_TRUE(source.ok()) << source.error().message;
  AgilexV2Protocol protocol;
  WheelOdometryIntegrator integrator;
  std::vector<CanFrame> seen;
  CanFrame frame;
  while (true) {
    auto status = (*source)->Next(frame, 100ms);
    ASSERT_TRUE(status.ok()) << status.error().message;
    if (*status == ReadStatus::kEndOfStream) break;
    ASSERT_EQ(*status, ReadStatus::kFrame);
    seen.push_back(frame);
    integrator.AddEvent(protocol.Decode(frame));
  }
  EXPECT_EQ(seen, frames_);
  EXPECT_EQ((*source)->stats().frames, frames_.size());
  EXPECT_NEAR(integrator.latest().pose.x_m, 0.5, 1e-9);
  EXPECT_EQ(integrator.stats().linear_velocity_mismatches, 0U);
  EXPECT_EQ(protocol.stats().rolling_counter_skips, 0U);
  EXPECT_EQ((*source)->Next(frame, 1ms).value(), ReadStatus::kEndOfStream);
}

TEST_F(CandumpFrameSourceTest, RealTimePacingAndReceiveStamps) {
  io::ReplayClock clock;
  clock.pacing = io::Pacing::kRealTime;
  clock.stamps = io::StampMode::kReceive;
  clock.speed = 10.0;  // 1 s of traffic in 0.1 s
  auto source = CandumpFrameSource::Open(path_, clock);
  ASSERT_TRUE(source.ok());
  CanFrame frame;
  std::int64_t start_ns = 0;
  std::size_t count = 0;
  while (true) {
    auto status = (*source)->Next(frame, 50ms);
    ASSERT_TRUE(status.ok());
    if (*status == ReadStatus::kEndOfStream) break;
    if (*status == ReadStatus::kTimeout) continue;
    if (count == 0) start_ns = frame.stamp_ns;
    const std::int64_t due_ns = start_ns + (frames_[count].stamp_ns - frames_[0].stamp_ns) / 10;
    EXPECT_GE(frame.stamp_ns + 1'000'000, due_ns) << "frame " << count << " early";
    EXPECT_LE(frame.stamp_ns, MonotonicNowNs());
    ++count;
  }
  EXPECT_EQ(count, frames_.size());
}

TEST(CandumpFrameSourceErrors, BadLineNamesFileAndLine) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("bad_" + std::to_string(::getpid()) + ".candump"))
          .string();
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("(1.000000) can0 311#0000000000000000\n(1.020000) can0 311#0000000000000\n", f);
    std::fclose(f);
  }
  auto source = CandumpFrameSource::Open(path);
  ASSERT_TRUE(source.ok());
  CanFrame frame;
  EXPECT_EQ((*source)->Next(frame, 1ms).value(), ReadStatus::kFrame);
  auto second = (*source)->Next(frame, 1ms);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.error().message.rfind(path + ":2: ", 0), 0U) << second.error().message;
  std::filesystem::remove(path);
  EXPECT_FALSE(CandumpFrameSource::Open(path).ok());
}

// SocketCAN needs a kernel with AF_CAN and a (v)can interface: the emulated board provides
// vcan0 (override with DOA_TEST_CAN_IFACE); natively these tests skip.
std::unique_ptr<SocketCanFrameSource> OpenOrSkip(const SocketCanOptions& options,
                                                 std::string* skip_reason) {
  auto source = SocketCanFrameSource::Open(options);
  if (!source.ok()) {
    *skip_reason = source.error().message;
    return nullptr;
  }
  return std::move(source.value());
}

std::string TestInterface() {
  const char* name = std::getenv("DOA_TEST_CAN_IFACE");
  return name != nullptr ? name : "vcan0";
}

TEST(SocketCanFrameSourceTest, ReportsAMissingKernelOrInterfaceClearly) {
  SocketCanOptions options;
  options.interface_name = "nocan7";
  auto source = SocketCanFrameSource::Open(options);
  ASSERT_FALSE(source.ok());
  const std::string& message = source.error().message;
  EXPECT_TRUE(message.find("SocketCAN is not available") != std::string::npos ||
              message.find("no CAN interface nocan7") != std::string::npos)
      << message;
}

TEST(SocketCanFrameSourceTest, KernelFiltersStampsTimeoutAndShutdown) {
  SocketCanOptions options;
  options.interface_name = TestInterface();
  AgilexV2Protocol protocol;
  options.standard_ids.assign(protocol.used_ids().begin(), protocol.used_ids().end());
  std::string reason;
  auto receiver = OpenOrSkip(options, &reason);
  if (!receiver)
    GTEST_SKIP() << "SocketCAN test needs AF_CAN and " << options.interface_name << ": " << reason;
  SocketCanOptions sender_options;
  sender_options.interface_name = options.interface_name;
  auto sender = OpenOrSkip(sender_options, &reason);
  ASSERT_NE(sender, nullptr) << reason;

  const std::int64_t before_ns = MonotonicNowNs();
  CanFrame unused;
  unused.id = 0x123;  // not an AgileX id: the kernel filter drops it
  unused.dlc = 8;
  ASSERT_TRUE(sender->Send(unused).ok());
  ASSERT_TRUE(sender->Send(agilex::EncodeWheelOdometers({1000, -1000}, 0)).ok());
  ASSERT_TRUE(sender->Send(agilex::EncodeMotionState({300, 20, 0}, 0)).ok());

  CanFrame frame;
  auto status = receiver->Next(frame, 2s);
  ASSERT_TRUE(status.ok()) << status.error().message;
  ASSERT_EQ(*status, ReadStatus::kFrame);
  EXPECT_EQ(frame.id, agilex::kOdometryId);
  EXPECT_EQ(agilex::DecodeWheelOdometers(frame)->right_mm, -1000);
  EXPECT_GE(frame.stamp_ns, before_ns);
  EXPECT_LE(frame.stamp_ns, MonotonicNowNs());
  status = receiver->Next(frame, 2s);
  ASSERT_TRUE(status.ok());
  ASSERT_EQ(*status, ReadStatus::kFrame);
  EXPECT_EQ(frame.id, agilex::kMotionStateId);
  EXPECT_EQ(receiver->Next(frame, 50ms).value(), ReadStatus::kTimeout);  // 0x123 never came
  EXPECT_EQ(receiver->stats().frames, 2U);

  std::thread stopper([&] {
    std::this_thread::sleep_for(50ms);
    receiver->RequestShutdown();
  });
  status = receiver->Next(frame, 30s);
  stopper.join();
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(*status, ReadStatus::kShutdown);
}

// Runs an `ip` command (busybox or iproute2); false when it failed.
bool Ip(const std::string& arguments) {
  return std::system(("ip " + arguments + " >/dev/null 2>&1").c_str()) == 0;
}

// Calls Next() for `duration`, counting calls and errors; true once a frame arrived.
struct Drain {
  int calls = 0;
  int errors = 0;
  int frames = 0;
};
Drain DrainFor(SocketCanFrameSource& source, std::chrono::milliseconds duration,
               bool stop_at_frame) {
  Drain d;
  const auto end = std::chrono::steady_clock::now() + duration;
  CanFrame frame;
  while (std::chrono::steady_clock::now() < end) {
    ++d.calls;
    auto next = source.Next(frame, 50ms);
    if (!next.ok()) {
      ++d.errors;
    } else if (*next == ReadStatus::kFrame) {
      ++d.frames;
      if (stop_at_frame) break;
    }
  }
  return d;
}

// Sends until the kernel takes the frame (a socket that saw its link go down reports that once).
bool SendSoon(SocketCanFrameSource& sender, const CanFrame& frame) {
  for (int i = 0; i < 5; ++i) {
    if (sender.Send(frame).ok()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

// Issue 23 item 3: with the link down, poll() reported POLLERR at once on every call and the
// odometry thread (SCHED_FIFO on the robot) spun at 100 % while its heartbeat kept moving. Now
// the error is read, reported once and followed by a pause; a vanished interface (USB-CAN
// unplugged: `ip link del`) is reopened by name when it comes back. Needs root and `ip`: runs on
// the emulated board, where it takes vcan0 down and re-creates it.
TEST(SocketCanFrameSourceTest, LinkDownAndUpAndAVanishedInterfaceNeitherSpinNorStick) {
  SocketCanOptions options;
  options.interface_name = TestInterface();
  options.wait_for_interface = true;
  std::string reason;
  auto receiver = OpenOrSkip(options, &reason);
  if (!receiver)
    GTEST_SKIP() << "SocketCAN test needs AF_CAN and " << options.interface_name << ": " << reason;
  if (::geteuid() != 0 || !Ip("link show " + options.interface_name)) {
    GTEST_SKIP() << "needs root and the ip tool to take " << options.interface_name << " down";
  }
  SocketCanOptions sender_options;
  sender_options.interface_name = options.interface_name;
  auto sender = OpenOrSkip(sender_options, &reason);
  ASSERT_NE(sender, nullptr) << reason;
  const CanFrame frame = agilex::EncodeWheelOdometers({1, 2}, 0);
  ASSERT_TRUE(sender->Send(frame).ok());
  EXPECT_EQ(DrainFor(*receiver, 1s, true).frames, 1);

  // Down for a second: a few errors and timeouts, not thousands of immediate returns.
  ASSERT_TRUE(Ip("link set " + options.interface_name + " down"));
  const Drain down = DrainFor(*receiver, 1s, false);
  ASSERT_TRUE(Ip("link set " + options.interface_name + " up"));
  std::printf("link down 1 s: %d calls, %d errors\n", down.calls, down.errors);
  EXPECT_LE(down.calls, 40) << "Next() must wait, not return at once";
  EXPECT_GE(down.errors, 1) << "the link going down is reported";
  EXPECT_LE(down.errors, 12);
  ASSERT_TRUE(SendSoon(*sender, frame));
  EXPECT_EQ(DrainFor(*receiver, 2s, true).frames, 1) << "frames again once the link is up";

  // Unplugged and replugged: the interface is deleted and created again (a new ifindex).
  ASSERT_TRUE(Ip("link del " + options.interface_name));
  const Drain gone = DrainFor(*receiver, 1s, false);
  ASSERT_TRUE(Ip("link add dev " + options.interface_name + " type vcan"));
  ASSERT_TRUE(Ip("link set " + options.interface_name + " up"));
  std::printf("interface gone 1 s: %d calls, %d errors\n", gone.calls, gone.errors);
  EXPECT_LE(gone.calls, 40);
  EXPECT_FALSE(receiver->connected()) << "a vanished interface closes the socket";
  auto new_sender = OpenOrSkip(sender_options, &reason);
  ASSERT_NE(new_sender, nullptr) << reason;
  bool received = false;
  for (int i = 0; i < 40 && !received; ++i) {  // the receiver retries every 0.1..2 s
    ASSERT_TRUE(new_sender->Send(frame).ok());
    received = DrainFor(*receiver, 150ms, true).frames == 1;
  }
  EXPECT_TRUE(received) << "the replugged interface is reopened";
  EXPECT_EQ(receiver->link_stats().reopens, 1U);
}

}  // namespace
}  // namespace doa::can_odom
