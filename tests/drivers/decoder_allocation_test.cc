// The per-byte/per-scan path allocates nothing after construction: a counting global operator
// new (this test binary only) brackets feeding many revolutions through the decoder.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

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
  const std::size_t before = g_allocations.load();
  ASSERT_GT(before, 0U) << "the counting operator new is not in use";
  for (std::size_t pos = 0; pos < bytes.size(); pos += 97) {
    const std::size_t n = std::min<std::size_t>(97, bytes.size() - pos);
    decoder.Feed(std::span<const std::uint8_t>(bytes.data() + pos, n),
                 static_cast<std::int64_t>(pos) * 20'000, sink);
  }
  decoder.Flush(sink);
  const std::size_t after = g_allocations.load();
  EXPECT_EQ(after, before);
  EXPECT_GT(sink.beams, 9U * 1667U);
  EXPECT_GE(decoder.parser().stats().resyncs, 1U);
}

}  // namespace
}  // namespace doa::m10p
