// Bounded single-producer/single-consumer ring between two daemon threads, in the style of
// rigtorp/SPSCQueue: each side loads its own index relaxed, keeps a cached copy of the other
// side's index and reloads it (acquire) only when the ring looks full or empty, and publishes
// with release. A full ring never blocks the producer: it drops the newest item (kDropNewest,
// no read-modify-write at all) or evicts the oldest one (kDropOldest) and counts the drop.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <type_traits>

namespace doa::daemon {

// The A72's cache line is 64 B; GCC's hardware_destructive_interference_size says 256 for
// generic aarch64, which would only waste memory here.
inline constexpr std::size_t kCacheLineBytes = 64;

enum class DropPolicy {
  kDropNewest,  // a full ring rejects the new item: the consumer sees a gap at the end
  kDropOldest,  // a full ring evicts its oldest item: the consumer always gets the freshest
};

namespace internal {

// Slot storage for kDropNewest: a plain T, because a slot is only ever touched by the side
// that owns it according to the two indices.
template <class T>
class PlainSlots {
 public:
  explicit PlainSlots(std::size_t count) : slots_(std::make_unique<T[]>(count)) {}
  void Write(std::size_t slot, const T& item) { slots_[slot] = item; }
  void Read(std::size_t slot, T& out) const { out = slots_[slot]; }

 private:
  std::unique_ptr<T[]> slots_;
};

// Slot storage for kDropOldest: the producer may overwrite the slot the consumer is copying
// (after evicting it), so every byte goes through atomic words, stored with release and loaded
// with acquire: a consumer that reads any overwritten word therefore also sees the eviction
// that preceded it, and its CAS on tail fails (the seqlock argument, see seqlock.h). Per-word
// ordering instead of fences because ThreadSanitizer does not model atomic_thread_fence.
template <class T>
class AtomicWordSlots {
 public:
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;

  explicit AtomicWordSlots(std::size_t count)
      : words_(std::make_unique<std::atomic<std::uint64_t>[]>(count * kWords)) {}

  void Write(std::size_t slot, const T& item) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(&item);
    std::atomic<std::uint64_t>* words = &words_[slot * kWords];
    for (std::size_t i = 0; i < kWords; ++i) {
      std::uint64_t word = 0;
      std::memcpy(&word, bytes + i * 8, WordBytes(i));
      words[i].store(word, std::memory_order_release);
    }
  }
  void Read(std::size_t slot, T& out) const {
    auto* bytes = reinterpret_cast<unsigned char*>(&out);
    const std::atomic<std::uint64_t>* words = &words_[slot * kWords];
    for (std::size_t i = 0; i < kWords; ++i) {
      const std::uint64_t word = words[i].load(std::memory_order_acquire);
      std::memcpy(bytes + i * 8, &word, WordBytes(i));
    }
  }

 private:
  static constexpr std::size_t WordBytes(std::size_t i) {
    return i + 1 < kWords ? 8 : sizeof(T) - 8 * (kWords - 1);
  }
  std::unique_ptr<std::atomic<std::uint64_t>[]> words_;
};

}  // namespace internal

template <class T, DropPolicy kPolicy>
class SpscQueue {
  static_assert(std::is_trivially_copyable_v<T>, "slots are copied, never constructed in place");

 public:
  // capacity >= 1 items; the slots are allocated here, never afterwards.
  explicit SpscQueue(std::size_t capacity)
      : capacity_(capacity < 1 ? 1 : capacity), slots_(capacity_) {}
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  // Producer side. Returns false when the item (kDropNewest) or the oldest queued item
  // (kDropOldest) was dropped; either way the drop is counted and nothing blocks.
  [[nodiscard]] bool try_push(const T& item) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    bool dropped = false;
    if (head - producer_cached_tail_ >= capacity_) {
      producer_cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head - producer_cached_tail_ >= capacity_) {
        if constexpr (kPolicy == DropPolicy::kDropNewest) {
          drops_.store(drops_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
          return false;
        } else {
          // Evict the oldest item. The CAS fails only if the consumer popped it meanwhile,
          // in which case there is room now.
          std::uint64_t expected = producer_cached_tail_;
          if (tail_.compare_exchange_strong(expected, expected + 1, std::memory_order_acq_rel,
                                            std::memory_order_acquire)) {
            producer_cached_tail_ = expected + 1;
            drops_.store(drops_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
            dropped = true;
          } else {
            producer_cached_tail_ = expected;
          }
        }
      }
    }
    slots_.Write(static_cast<std::size_t>(head % capacity_), item);
    head_.store(head + 1, std::memory_order_release);
    return !dropped;
  }

  // Consumer side. Returns false when the ring is empty.
  [[nodiscard]] bool try_pop(T& out) {
    while (true) {
      const std::uint64_t tail = tail_.load(std::memory_order_acquire);
      // >=: under kDropOldest the producer's evictions can move tail past the cached head.
      if (tail >= consumer_cached_head_) {
        consumer_cached_head_ = head_.load(std::memory_order_acquire);
        if (tail >= consumer_cached_head_) return false;
      }
      slots_.Read(static_cast<std::size_t>(tail % capacity_), out);
      if constexpr (kPolicy == DropPolicy::kDropNewest) {
        // Only the consumer moves tail under this policy: a plain release store suffices.
        tail_.store(tail + 1, std::memory_order_release);
        return true;
      } else {
        std::uint64_t expected = tail;
        if (tail_.compare_exchange_strong(expected, tail + 1, std::memory_order_acq_rel,
                                          std::memory_order_acquire)) {
          return true;
        }
        // The producer evicted this item while we copied it: the copy may be torn, retry.
      }
    }
  }

  // Producer side: whether try_push would succeed without dropping anything. Only the consumer
  // frees room, so a true answer stays true until the producer pushes. For lossless replays,
  // where the producer waits for room instead of dropping.
  bool has_room() {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - producer_cached_tail_ < capacity_) return true;
    producer_cached_tail_ = tail_.load(std::memory_order_acquire);
    return head - producer_cached_tail_ < capacity_;
  }

  // Either side; exact only when the other side is idle.
  std::size_t size_approx() const {
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    return head > tail ? static_cast<std::size_t>(head - tail) : 0;
  }
  bool empty_approx() const { return size_approx() == 0; }
  std::size_t capacity() const { return capacity_; }
  // Items the producer dropped (either policy); any thread may read it.
  std::uint64_t drops() const { return drops_.load(std::memory_order_relaxed); }

 private:
  using Slots = std::conditional_t<kPolicy == DropPolicy::kDropNewest, internal::PlainSlots<T>,
                                   internal::AtomicWordSlots<T>>;

  const std::size_t capacity_;
  Slots slots_;
  // Monotonic 64-bit indices (they do not wrap in the life of the robot); slot = index % capacity.
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> head_{0};
  std::uint64_t producer_cached_tail_ = 0;
  std::atomic<std::uint64_t> drops_{0};
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> tail_{0};
  std::uint64_t consumer_cached_head_ = 0;
  // alignas on the members makes sizeof a multiple of 64, so nothing after the queue shares
  // the consumer's line.
};

}  // namespace doa::daemon
