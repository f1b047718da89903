#include "daemon/disk_writer.h"

#include <pthread.h>

#include <fstream>

namespace doa::daemon {
namespace {
constexpr std::size_t kMaxPendingLineBytes = 64 * 1024;
}

DiskWriter::DiskWriter(std::size_t max_jobs) : max_jobs_(max_jobs), thread_([this] { Run(); }) {}

DiskWriter::~DiskWriter() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

std::optional<std::uint64_t> DiskWriter::Submit(Job job) {
  std::uint64_t ticket = 0;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (jobs_.size() + (busy_ ? 1 : 0) >= max_jobs_) return std::nullopt;
    ticket = next_ticket_++;
    jobs_.emplace_back(ticket, std::move(job));
  }
  wake_.notify_one();
  return ticket;
}

void DiskWriter::AppendLine(const std::string& path, const std::string& line) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (lines_.size() + line.size() + 1 > kMaxPendingLineBytes ||
        (!lines_.empty() && path != lines_path_)) {
      ++lines_dropped_;
      return;
    }
    lines_path_ = path;
    lines_ += line;
    lines_ += '\n';
  }
  wake_.notify_one();
}

std::vector<DiskWriter::Done> DiskWriter::TakeDone() {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<Done> done;
  done.swap(done_);
  return done;
}

void DiskWriter::WaitIdle() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return jobs_.empty() && !busy_ && lines_.empty(); });
}

std::uint64_t DiskWriter::lines_dropped() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return lines_dropped_;
}

void DiskWriter::Run() {
  pthread_setname_np(pthread_self(), "doa-disk");
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stop_ || !jobs_.empty() || !lines_.empty(); });
    if (!lines_.empty()) {
      std::string lines;
      lines.swap(lines_);
      const std::string path = lines_path_;
      busy_ = true;
      lock.unlock();
      std::ofstream(path, std::ios::app) << lines;
      lock.lock();
      busy_ = false;
    }
    if (!jobs_.empty()) {
      auto [ticket, job] = std::move(jobs_.front());
      jobs_.pop_front();
      busy_ = true;
      lock.unlock();
      Result<std::string> result = job();
      lock.lock();
      busy_ = false;
      done_.push_back({ticket, std::move(result)});
    }
    if (jobs_.empty() && lines_.empty()) {
      idle_.notify_all();
      if (stop_) return;
    }
  }
}

}  // namespace doa::daemon
