// An SpscQueue whose drop policy is chosen at run time ([queues] in the configuration), plus the
// lossless push a paced-out replay uses: wait for room instead of dropping, so that a replay
// played as fast as possible gives the same result however the threads are scheduled.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <thread>

#include "daemon/spsc_queue.h"

namespace doa::daemon {

template <class T>
class Channel {
 public:
  Channel(std::size_t capacity, DropPolicy policy) {
    if (policy == DropPolicy::kDropNewest) {
      newest_ = std::make_unique<SpscQueue<T, DropPolicy::kDropNewest>>(capacity);
    } else {
      oldest_ = std::make_unique<SpscQueue<T, DropPolicy::kDropOldest>>(capacity);
    }
  }

  // Producer: false when something was dropped (counted in drops()).
  [[nodiscard]] bool try_push(const T& item) {
    return newest_ ? newest_->try_push(item) : oldest_->try_push(item);
  }
  // Producer: waits (sleeping) until there is room, then pushes; false only when `stop` was set
  // first, in which case nothing was pushed.
  bool push_waiting(const T& item, const std::atomic<bool>& stop) {
    while (!has_room()) {
      if (stop.load(std::memory_order_relaxed)) return false;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return try_push(item);
  }
  // Consumer.
  [[nodiscard]] bool try_pop(T& out) {
    return newest_ ? newest_->try_pop(out) : oldest_->try_pop(out);
  }

  bool has_room() { return newest_ ? newest_->has_room() : oldest_->has_room(); }
  std::size_t size_approx() const {
    return newest_ ? newest_->size_approx() : oldest_->size_approx();
  }
  std::uint64_t drops() const { return newest_ ? newest_->drops() : oldest_->drops(); }

 private:
  std::unique_ptr<SpscQueue<T, DropPolicy::kDropNewest>> newest_;
  std::unique_ptr<SpscQueue<T, DropPolicy::kDropOldest>> oldest_;
};

}  // namespace doa::daemon
