// The per-byte/per-scan path allocates nothing after construction: a counting global operator
// new (this test binary only) brackets feeding many revolutions through the decoder and the
// backlog restamper.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "drivers/m10p/backlog_restamper.h"
#include "drivers/m10p/m10p_decoder.h"
#include "m10p_test_stream.h"

namespace {
std::atomic<std::size_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace doa::m10p {
namespace {

class CountingSink : public ScanSink {
 public:
  void OnScan(const LaserScan& scan) override { beams += scan.beam_count; }
  std::size_t beams = 0;
};

TEST(DecoderAllocationTest, FeedingRevolutionsAllocatesNothing) {
  StreamWriterOptions options;
  options.start_angle_offset_cdeg = 333;  // straddling packets too
  const testing::TestStream stream = testing::MakeTestStream(options, 24 * 10);
  std::vector<std::uint8_t> bytes = stream.bytes;
  bytes.insert(bytes.begin() + 5000, {0xA5, 0x5A, 0x00, 0x30, 0x01});  // and a resync
  M10pDecoder decoder;
  CountingSink sink;
  BacklogRestamper restamper(sink);  // its hold is sized here, at construction
  const std::size_t before = g_allocations.load();
  ASSERT_GT(before, 0U) << "the counting operator new is not in use";
  for (std::size_t pos = 0; pos < bytes.size(); pos += 97) {
    const std::size_t n = std::min<std::size_t>(97, bytes.size() - pos);
    // The middle third arrives as a backlog (all at the end of a stall), so the restamper
    // holds and corrects revolutions too.
    const std::size_t third = bytes.size() / 3;
    const std::size_t stamp_pos = pos >= third && pos < 2 * third ? 2 * third + pos / 100 : pos;
    decoder.Feed(std::span<const std::uint8_t>(bytes.data() + pos, n),
                 static_cast<std::int64_t>(stamp_pos) * 20'000, restamper);
  }
  decoder.Flush(restamper);
  restamper.ReleaseAll();
  const std::size_t after = g_allocations.load();
  EXPECT_EQ(after, before);
  EXPECT_GT(sink.beams, 9U * 1667U);
  EXPECT_GE(decoder.parser().stats().resyncs, 1U);
  EXPECT_GE(restamper.stats().restamped_scans, 2U);
}

}  // namespace
}  // namespace doa::m10p
