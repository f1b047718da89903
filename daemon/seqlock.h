// Latest-value cell for one writer and any number of readers (the latest pose, the latest
// odometry sample): the writer never waits, a reader retries while a write is in progress.
//
// Sequence counter odd = write in progress. The payload is read and written as atomic words,
// so a reader overlapping a write is not a data race (and TSan agrees). Ordering follows
// H.-J. Boehm, "Can seqlocks get along with programming language memory models?" (MSPC 2012),
// in its fence-free form (ThreadSanitizer does not model fences):
//   writer  seq = odd (relaxed); words (release); seq = even (release)
//   reader  seq (acquire); words (acquire); seq again (relaxed)
// A reader that sees any word of a newer write thereby sees seq = odd or later and retries.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "daemon/spsc_queue.h"

namespace doa::daemon {

template <class T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>, "the payload is copied word by word");

 public:
  Seqlock() {
    Store(T{});
    sequence_.store(0, std::memory_order_relaxed);
  }
  Seqlock(const Seqlock&) = delete;
  Seqlock& operator=(const Seqlock&) = delete;

  // Single writer.
  void Store(const T& value) {
    const std::uint64_t sequence = sequence_.load(std::memory_order_relaxed);
    sequence_.store(sequence + 1, std::memory_order_relaxed);
    std::array<std::uint64_t, kWords> words{};
    std::memcpy(words.data(), &value, sizeof(T));
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(words[i], std::memory_order_release);
    sequence_.store(sequence + 2, std::memory_order_release);
  }

  // Any reader; false when a write overlapped (the caller may retry or keep its last value).
  [[nodiscard]] bool TryLoad(T& out, std::uint64_t* generation = nullptr) const {
    const std::uint64_t before = sequence_.load(std::memory_order_acquire);
    if (before & 1U) return false;
    std::array<std::uint64_t, kWords> words{};
    for (std::size_t i = 0; i < kWords; ++i) words[i] = words_[i].load(std::memory_order_acquire);
    if (sequence_.load(std::memory_order_relaxed) != before) return false;
    std::memcpy(static_cast<void*>(&out), words.data(), sizeof(T));
    if (generation != nullptr) *generation = before / 2;
    return true;
  }

  // Retries until a consistent copy is read; the writer holds the odd state for a few dozen
  // nanoseconds, so this terminates quickly unless the writer thread died mid-store.
  T Load(std::uint64_t* generation = nullptr) const {
    T value{};
    while (!TryLoad(value, generation)) {
    }
    return value;
  }

  // Number of completed stores: a reader compares it with its last one to see a new value.
  std::uint64_t Generation() const { return sequence_.load(std::memory_order_acquire) / 2; }

 private:
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> sequence_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

}  // namespace doa::daemon
