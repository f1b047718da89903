#include "daemon/spsc_queue.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <thread>

namespace doa::daemon {
namespace {

// Large enough that a torn copy would show: every word derives from the sequence number.
struct Item {
  std::uint64_t sequence = 0;
  std::array<std::uint64_t, 31> payload{};

  static Item Make(std::uint64_t sequence) {
    Item item;
    item.sequence = sequence;
    for (std::size_t i = 0; i < item.payload.size(); ++i) item.payload[i] = sequence * 31 + i;
    return item;
  }
  bool Consistent() const {
    for (std::size_t i = 0; i < payload.size(); ++i) {
      if (payload[i] != sequence * 31 + i) return false;
    }
    return true;
  }
};

TEST(SpscQueue, FifoOrderAndEmpty) {
  SpscQueue<int, DropPolicy::kDropNewest> queue(3);
  int out = 0;
  EXPECT_FALSE(queue.try_pop(out));
  EXPECT_TRUE(queue.try_push(1));
  EXPECT_TRUE(queue.try_push(2));
  EXPECT_EQ(queue.size_approx(), 2U);
  ASSERT_TRUE(queue.try_pop(out));
  EXPECT_EQ(out, 1);
  EXPECT_TRUE(queue.try_push(3));
  EXPECT_TRUE(queue.try_push(4));
  for (int expected : {2, 3, 4}) {
    ASSERT_TRUE(queue.try_pop(out));
    EXPECT_EQ(out, expected);
  }
  EXPECT_FALSE(queue.try_pop(out));
  EXPECT_EQ(queue.drops(), 0U);
}

TEST(SpscQueue, DropNewestRejectsAndCountsWhenFull) {
  SpscQueue<int, DropPolicy::kDropNewest> queue(2);
  EXPECT_TRUE(queue.try_push(1));
  EXPECT_TRUE(queue.try_push(2));
  EXPECT_FALSE(queue.try_push(3));
  EXPECT_FALSE(queue.try_push(4));
  EXPECT_EQ(queue.drops(), 2U);
  int out = 0;
  ASSERT_TRUE(queue.try_pop(out));
  EXPECT_EQ(out, 1);
  ASSERT_TRUE(queue.try_pop(out));
  EXPECT_EQ(out, 2);
  EXPECT_FALSE(queue.try_pop(out));
}

TEST(SpscQueue, DropOldestEvictsAndKeepsTheFreshest) {
  SpscQueue<int, DropPolicy::kDropOldest> queue(2);
  EXPECT_TRUE(queue.try_push(1));
  EXPECT_TRUE(queue.try_push(2));
  EXPECT_FALSE(queue.try_push(3));  // evicts 1
  EXPECT_FALSE(queue.try_push(4));  // evicts 2
  EXPECT_EQ(queue.drops(), 2U);
  EXPECT_EQ(queue.size_approx(), 2U);
  int out = 0;
  ASSERT_TRUE(queue.try_pop(out));
  EXPECT_EQ(out, 3);
  ASSERT_TRUE(queue.try_pop(out));
  EXPECT_EQ(out, 4);
  EXPECT_FALSE(queue.try_pop(out));
}

TEST(SpscQueue, CapacityOneStillWorks) {
  SpscQueue<int, DropPolicy::kDropOldest> queue(1);
  EXPECT_TRUE(queue.try_push(7));
  EXPECT_FALSE(queue.try_push(8));
  int out = 0;
  ASSERT_TRUE(queue.try_pop(out));
  EXPECT_EQ(out, 8);
}

TEST(SpscQueue, IndicesSitOnTheirOwnCacheLines) {
  EXPECT_EQ(alignof(SpscQueue<int, DropPolicy::kDropNewest>), kCacheLineBytes);
  EXPECT_EQ(sizeof(SpscQueue<int, DropPolicy::kDropNewest>) % kCacheLineBytes, 0U);
}

// Two threads, a small ring so that it is full most of the time: every item arrives intact, in
// order, and pushed = popped + dropped.
template <DropPolicy kPolicy>
void StressTwoThreads(std::uint64_t items) {
  SpscQueue<Item, kPolicy> queue(4);
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t sequence = 1; sequence <= items; ++sequence) {
      (void)queue.try_push(Item::Make(sequence));
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t popped = 0;
  std::uint64_t last = 0;
  std::uint64_t torn = 0;
  std::uint64_t out_of_order = 0;
  Item item;
  const auto record = [&] {
    ++popped;
    if (!item.Consistent()) ++torn;
    if (item.sequence <= last) ++out_of_order;
    last = item.sequence;
  };
  while (true) {
    if (queue.try_pop(item)) {
      record();
    } else if (done.load(std::memory_order_acquire)) {
      while (queue.try_pop(item)) record();  // what the producer pushed before `done`
      break;
    }
  }
  producer.join();
  EXPECT_EQ(torn, 0U);
  EXPECT_EQ(out_of_order, 0U);
  EXPECT_EQ(popped + queue.drops(), items);
  if constexpr (kPolicy == DropPolicy::kDropOldest) {
    EXPECT_EQ(last, items) << "drop-oldest must never lose the newest item";
  }
}

TEST(SpscQueueStress, DropNewestTwoThreads) { StressTwoThreads<DropPolicy::kDropNewest>(200'000); }
TEST(SpscQueueStress, DropOldestTwoThreads) { StressTwoThreads<DropPolicy::kDropOldest>(200'000); }

}  // namespace
}  // namespace doa::daemon
