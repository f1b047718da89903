// A fixed pool of threads for per-particle work (scan matching). Run(n, f) calls f(i) once for
// every i < n, on the pool and the calling thread, and returns when all are done. Each f(i) must
// write only its own slot, so the result does not depend on the number of workers.
// No allocation per call: the task is passed as a function pointer and a context.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace doa::slam {

class WorkerPool {
 public:
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  template <class F>
  void Run(std::size_t count, F& task) {
    RunRaw(
        count, [](void* ctx, std::size_t i) { (*static_cast<F*>(ctx))(i); }, &task);
  }
  int threads() const { return static_cast<int>(workers_.size()); }

 private:
  using Trampoline = void (*)(void*, std::size_t);
  void RunRaw(std::size_t count, Trampoline fn, void* ctx);
  void WorkerLoop();
  void Drain();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_;
  std::condition_variable done_;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  Trampoline fn_ = nullptr;
  void* ctx_ = nullptr;
  std::size_t count_ = 0;
  std::atomic<std::size_t> next_{0};
  std::size_t finished_ = 0;  // workers done with the current generation (guarded by mutex_)
};

}  // namespace doa::slam
