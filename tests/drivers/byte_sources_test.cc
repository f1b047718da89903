// The M10P byte sources: pipe, regular file, pty at the real byte rate, shutdown, and the
// libserialport source's error path (its live path runs in the emulated board).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>
#include <vector>

#include "common/monotonic_clock.h"
#include "drivers/m10p/fd_byte_source.h"
#include "drivers/m10p/m10p_decoder.h"
#include "drivers/m10p/serial_byte_source.h"
#include "m10p_test_stream.h"

namespace doa::m10p {
namespace {

using namespace std::chrono_literals;
using testing::CollectingSink;
using testing::MakeTestStream;
using testing::TestStream;

// Reads until end of stream, shutdown or `max_scans`, decoding everything.
struct ReadOutcome {
  ReadStatus last_status = ReadStatus::kTimeout;
  std::size_t bytes = 0;
  std::size_t reads = 0;
};
ReadOutcome ReadAll(ByteSource& source, M10pDecoder& decoder, ScanSink& sink,
                    std::chrono::milliseconds give_up_after = 10s) {
  ReadOutcome outcome;
  std::array<std::uint8_t, 512> buffer{};
  const std::int64_t give_up_ns = MonotonicNowNs() + give_up_after.count() * 1'000'000;
  while (MonotonicNowNs() < give_up_ns) {
    auto read = source.Read(buffer, 200ms);
    EXPECT_TRUE(read.ok()) << read.error().message;
    if (!read.ok()) break;
    outcome.last_status = read->status;
    if (read->status == ReadStatus::kData) {
      outcome.bytes += read->bytes;
      ++outcome.reads;
      decoder.Feed(std::span<const std::uint8_t>(buffer.data(), read->bytes), read->stamp_ns, sink);
    } else if (read->status != ReadStatus::kTimeout) {
      break;
    }
  }
  return outcome;
}

TEST(FdByteSourceTest, PipeDeliversEveryByteThenEndOfStream) {
  const TestStream stream = MakeTestStream({}, 24 * 4);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  auto source = FdByteSource::Adopt(fds[0], "test pipe");
  ASSERT_TRUE(source.ok()) << source.error().message;
  std::thread writer([&] {
    std::mt19937 prng(42);
    std::uniform_int_distribution<std::size_t> size(1, 700);
    std::size_t pos = 0;
    while (pos < stream.bytes.size()) {
      const std::size_t n = std::min(size(prng), stream.bytes.size() - pos);
      ASSERT_EQ(::write(fds[1], stream.bytes.data() + pos, n), static_cast<ssize_t>(n));
      pos += n;
    }
    ::close(fds[1]);
  });
  M10pDecoder decoder;
  CollectingSink sink;
  const ReadOutcome outcome = ReadAll(**source, decoder, sink);
  writer.join();
  EXPECT_EQ(outcome.last_status, ReadStatus::kEndOfStream);
  EXPECT_EQ(outcome.bytes, stream.bytes.size());
  decoder.Flush(sink);
  EXPECT_EQ(sink.scans.size(), 4U);
  EXPECT_EQ(decoder.parser().stats().resyncs, 0U);
  // End of stream repeats.
  std::array<std::uint8_t, 8> buffer{};
  EXPECT_EQ((*source)->Read(buffer, 10ms)->status, ReadStatus::kEndOfStream);
}

TEST(FdByteSourceTest, RegularFileIsReadAsFastAsPossible) {
  const TestStream stream = MakeTestStream({}, 24 * 2);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("m10p_file_" + std::to_string(::getpid()) + ".bin"))
                               .string();
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(stream.bytes.data()),
             static_cast<std::streamsize>(stream.bytes.size()));
  auto source = FdByteSource::Open(path);
  ASSERT_TRUE(source.ok()) << source.error().message;
  EXPECT_EQ((*source)->Describe(), "fd " + path);
  M10pDecoder decoder;
  CollectingSink sink;
  const ReadOutcome outcome = ReadAll(**source, decoder, sink);
  EXPECT_EQ(outcome.last_status, ReadStatus::kEndOfStream);
  EXPECT_EQ(outcome.bytes, stream.bytes.size());
  std::filesystem::remove(path);
  EXPECT_FALSE((*source)->Write(std::array<std::uint8_t, 1>{1}).ok());  // read-only file
}

TEST(FdByteSourceTest, MissingPathIsAClearError) {
  auto source = FdByteSource::Open("/nonexistent/ttyLIDAR");
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.error().message.find("/nonexistent/ttyLIDAR"), std::string::npos);
}

TEST(FdByteSourceTest, ShutdownWakesABlockedRead) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  auto source = FdByteSource::Adopt(fds[0], "idle pipe");
  ASSERT_TRUE(source.ok());
  std::thread stopper([&] {
    std::this_thread::sleep_for(50ms);
    (*source)->RequestShutdown();
  });
  std::array<std::uint8_t, 64> buffer{};
  // Without the wakeup this would return kTimeout after 30 s.
  auto read = (*source)->Read(buffer, 30s);
  stopper.join();
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(read->status, ReadStatus::kShutdown);
  EXPECT_EQ((*source)->Read(buffer, 30s)->status, ReadStatus::kShutdown);
  ::close(fds[1]);
}

// The pty test: a writer thread feeds recorded M10P bytes into a pty at the real rate
// (~58 kB/s) and the fd source + parser + assembler deliver every revolution.
TEST(PtyByteSourceTest, RealRateStreamLosesNoRevolution) {
  constexpr std::size_t kRevolutions = 30;  // ≈ 2 s at 58 kB/s
  constexpr double kBytesPerSecond = 58'000.0;
  const TestStream stream = MakeTestStream({}, 24 * kRevolutions);
  auto pty = OpenPtyPair();
  ASSERT_TRUE(pty.ok()) << pty.error().message;
  auto source = FdByteSource::Open(pty->slave_path);  // raw 500000 8N1 before any byte flows
  ASSERT_TRUE(source.ok()) << source.error().message;

  std::thread writer([&] {
    // 5 ms slices at the link rate, against absolute deadlines so the rate does not drift.
    constexpr auto kSlice = 5ms;
    const auto slice_bytes = static_cast<std::size_t>(kBytesPerSecond * 0.005);
    auto next = std::chrono::steady_clock::now();
    std::size_t pos = 0;
    while (pos < stream.bytes.size()) {
      const std::size_t n = std::min(slice_bytes, stream.bytes.size() - pos);
      std::size_t done = 0;
      while (done < n) {
        const ssize_t w = ::write(pty->master_fd, stream.bytes.data() + pos + done, n - done);
        if (w < 0 && errno == EINTR) continue;
        ASSERT_GT(w, 0) << std::strerror(errno);
        done += static_cast<std::size_t>(w);
      }
      pos += n;
      next += kSlice;
      std::this_thread::sleep_until(next);
    }
  });

  M10pDecoder decoder;
  CollectingSink sink;
  std::array<std::uint8_t, 256> buffer{};
  std::size_t received = 0;
  std::int64_t previous_stamp = 0;
  while (received < stream.bytes.size()) {
    auto read = (*source)->Read(buffer, 2s);
    ASSERT_TRUE(read.ok()) << read.error().message;
    ASSERT_EQ(read->status, ReadStatus::kData) << "stream stalled after " << received << " bytes";
    EXPECT_GE(read->stamp_ns, previous_stamp);
    previous_stamp = read->stamp_ns;
    received += read->bytes;
    decoder.Feed(std::span<const std::uint8_t>(buffer.data(), read->bytes), read->stamp_ns, sink);
  }
  writer.join();
  decoder.Flush(sink);
  ::close(pty->master_fd);
  EXPECT_EQ(received, stream.bytes.size());
  ASSERT_EQ(sink.scans.size(), kRevolutions);
  for (const LaserScan& scan : sink.scans) {
    EXPECT_EQ(scan.beam_count, 1667U);
    EXPECT_LT(scan.first_stamp_ns, scan.last_stamp_ns);
  }
  EXPECT_EQ(decoder.parser().stats().resyncs, 0U);
  EXPECT_EQ(decoder.parser().stats().data_packets, 24U * kRevolutions);
}

TEST(PtyByteSourceTest, HangUpIsEndOfStreamAndCommandsReachTheMaster) {
  auto pty = OpenPtyPair();
  ASSERT_TRUE(pty.ok()) << pty.error().message;
  auto source = FdByteSource::Open(pty->slave_path);
  ASSERT_TRUE(source.ok());
  const auto start = EncodeCommand(Command::kStart);
  ASSERT_TRUE((*source)->Write(start).ok());
  std::array<std::uint8_t, kCommandFrameBytes> echoed{};
  std::size_t got = 0;
  while (got < echoed.size()) {
    const ssize_t n = ::read(pty->master_fd, echoed.data() + got, echoed.size() - got);
    ASSERT_GT(n, 0);
    got += static_cast<std::size_t>(n);
  }
  EXPECT_EQ(echoed, start);  // raw mode: no byte translated
  ::close(pty->master_fd);
  std::array<std::uint8_t, 16> buffer{};
  auto read = (*source)->Read(buffer, 2s);
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(read->status, ReadStatus::kEndOfStream);
}

TEST(SerialByteSourceTest, MissingPortIsAClearError) {
  SerialPortOptions options;
  options.port_name = "/dev/ttyDOES_NOT_EXIST";
  auto source = SerialByteSource::Open(options);
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.error().message.find("/dev/ttyDOES_NOT_EXIST"), std::string::npos)
      << source.error().message;
}

// Live libserialport path: the emulated board exports DOA_TEST_SERIAL_PORT=/dev/ttyUSB0 while
// the host feeds an M10P stream into the emulated FTDI adapter.
TEST(SerialByteSourceTest, LivePortDeliversScans) {
  const char* port = std::getenv("DOA_TEST_SERIAL_PORT");
  if (port == nullptr) {
    GTEST_SKIP() << "set DOA_TEST_SERIAL_PORT to a serial port carrying an M10P stream (the "
                    "emulated board does for /dev/ttyUSB0); libserialport cannot open a pty";
  }
  SerialPortOptions options;
  options.port_name = port;
  auto source = SerialByteSource::Open(options);
  ASSERT_TRUE(source.ok()) << source.error().message;
  M10pDecoder decoder;
  CollectingSink sink;
  std::array<std::uint8_t, 512> buffer{};
  const std::int64_t give_up_ns = MonotonicNowNs() + 10'000'000'000;
  while (sink.scans.size() < 3 && MonotonicNowNs() < give_up_ns) {
    auto read = (*source)->Read(buffer, 500ms);
    ASSERT_TRUE(read.ok()) << read.error().message;
    if (read->status == ReadStatus::kData) {
      decoder.Feed(std::span<const std::uint8_t>(buffer.data(), read->bytes), read->stamp_ns, sink);
    }
  }
  EXPECT_GE(sink.scans.size(), 3U)
      << "parser stats: packets=" << decoder.parser().stats().data_packets
      << " resyncs=" << decoder.parser().stats().resyncs;
}

}  // namespace
}  // namespace doa::m10p
