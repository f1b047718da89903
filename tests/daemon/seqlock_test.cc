#include "daemon/seqlock.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "common/pose2d.h"

namespace doa::daemon {
namespace {

struct Stamped {
  std::int64_t stamp_ns = 0;
  Pose2D pose;
  std::uint64_t check = 0;  // = stamp_ns * 3 + 1 for a consistent copy
};

TEST(Seqlock, StoresAndLoadsWithGeneration) {
  Seqlock<Stamped> cell;
  EXPECT_EQ(cell.Generation(), 0U);
  cell.Store({5, {1.0, 2.0, 0.5}, 16});
  std::uint64_t generation = 0;
  const Stamped value = cell.Load(&generation);
  EXPECT_EQ(generation, 1U);
  EXPECT_EQ(value.stamp_ns, 5);
  EXPECT_EQ(value.pose, (Pose2D{1.0, 2.0, 0.5}));
  cell.Store({6, {}, 19});
  EXPECT_EQ(cell.Generation(), 2U);
}

// One writer, two readers: every copy a reader accepts is consistent and generations never go
// backwards.
TEST(SeqlockStress, OneWriterTwoReaders) {
  Seqlock<Stamped> cell;
  constexpr std::int64_t kWrites = 200'000;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::int64_t i = 1; i <= kWrites; ++i) {
      const double x = static_cast<double>(i);
      cell.Store({i, {x, -x, x * 0.5}, static_cast<std::uint64_t>(i) * 3 + 1});
    }
    done.store(true, std::memory_order_release);
  });
  std::vector<std::thread> readers;
  std::atomic<std::uint64_t> inconsistent{0};
  std::atomic<std::uint64_t> backwards{0};
  for (int r = 0; r < 2; ++r) {
    readers.emplace_back([&] {
      std::uint64_t last_generation = 0;
      std::int64_t last_stamp = 0;
      while (!done.load(std::memory_order_acquire)) {
        Stamped value;
        std::uint64_t generation = 0;
        if (!cell.TryLoad(value, &generation)) continue;
        if (generation == 0) continue;
        const double x = static_cast<double>(value.stamp_ns);
        if (value.check != static_cast<std::uint64_t>(value.stamp_ns) * 3 + 1 ||
            value.pose != Pose2D{x, -x, x * 0.5}) {
          inconsistent.fetch_add(1);
        }
        if (generation < last_generation || value.stamp_ns < last_stamp) backwards.fetch_add(1);
        last_generation = generation;
        last_stamp = value.stamp_ns;
      }
    });
  }
  writer.join();
  for (std::thread& reader : readers) reader.join();
  EXPECT_EQ(inconsistent.load(), 0U);
  EXPECT_EQ(backwards.load(), 0U);
  EXPECT_EQ(cell.Load().stamp_ns, kWrites);
}

}  // namespace
}  // namespace doa::daemon
