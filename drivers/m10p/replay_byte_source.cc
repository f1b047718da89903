#include "drivers/m10p/replay_byte_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/monotonic_clock.h"
#include "drivers/m10p/m10p_index.h"

namespace doa::m10p {

ReplayByteSource::ReplayByteSource(int fd, std::string bin_path, std::vector<PacketRecord> index,
                                   std::uint64_t file_bytes, const io::ReplayClock& clock)
    : fd_(fd),
      bin_path_(std::move(bin_path)),
      index_(std::move(index)),
      file_bytes_(file_bytes),
      clock_(clock) {}

ReplayByteSource::~ReplayByteSource() {
  if (fd_ >= 0) ::close(fd_);
}

Result<std::unique_ptr<ReplayByteSource>> ReplayByteSource::OpenFolder(
    const std::string& folder, const io::ReplayClock& clock) {
  return Open(folder + "/m10p.bin", folder + "/m10p.index", clock);
}

Result<std::unique_ptr<ReplayByteSource>> ReplayByteSource::Open(const std::string& bin_path,
                                                                 const std::string& index_path,
                                                                 const io::ReplayClock& clock) {
  if (!(clock.speed > 0.0)) return Error{"replay speed must be > 0"};
  Result<std::vector<PacketRecord>> index = ReadM10pIndexFile(index_path);
  if (!index.ok()) return index.error();
  const int fd = ::open(bin_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Error{"cannot open " + bin_path + ": " + std::strerror(errno)};
  struct stat info {};
  if (::fstat(fd, &info) != 0) {
    ::close(fd);
    return Error{"cannot stat " + bin_path + ": " + std::strerror(errno)};
  }
  const auto file_bytes = static_cast<std::uint64_t>(info.st_size);
  if (!index->empty() && index->back().offset_bytes >= file_bytes) {
    ::close(fd);
    return Error{index_path + ": last offset_bytes " + std::to_string(index->back().offset_bytes) +
                 " is beyond the end of " + bin_path + " (" + std::to_string(file_bytes) +
                 " bytes)"};
  }
  std::unique_ptr<ReplayByteSource> source(
      new ReplayByteSource(fd, bin_path, std::move(*index), file_bytes, clock));
  if (!source->wakeup_.ok()) return Error{"eventfd: " + std::string(std::strerror(errno))};
  return source;
}

Result<ByteRead> ReplayByteSource::Read(std::span<std::uint8_t> buffer,
                                        std::chrono::milliseconds timeout) {
  if (wakeup_.signalled()) return ByteRead{ReadStatus::kShutdown, 0, MonotonicNowNs()};
  if (next_packet_ >= index_.size() || next_offset_ >= file_bytes_) {
    return ByteRead{ReadStatus::kEndOfStream, 0, MonotonicNowNs()};
  }
  if (buffer.empty()) return Error{bin_path_ + ": Read() needs a non-empty buffer"};
  const std::int64_t recorded_ns = index_[next_packet_].stamp_ns;
  if (clock_.pacing == io::Pacing::kRealTime) {
    if (!clock_started_) {
      if (clock_.start_mono_ns == 0) clock_.start_mono_ns = MonotonicNowNs();
      if (clock_.origin_stamp_ns == io::ReplayClock::kUseFirstStamp) {
        clock_.origin_stamp_ns = index_.front().stamp_ns;
      }
      clock_started_ = true;
    }
    const std::int64_t wait_ns = clock_.DueMonoNs(recorded_ns) - MonotonicNowNs();
    if (wait_ns > 0) {
      const auto wait = std::min<std::int64_t>(wait_ns, timeout.count() * 1'000'000);
      const io::WaitOutcome outcome = io::WaitForFd(
          -1, POLLIN, wakeup_, std::chrono::milliseconds((wait + 999'999) / 1'000'000));
      if (outcome.result == io::WaitResult::kWoken) {
        return ByteRead{ReadStatus::kShutdown, 0, MonotonicNowNs()};
      }
      if (MonotonicNowNs() < clock_.DueMonoNs(recorded_ns)) {
        return ByteRead{ReadStatus::kTimeout, 0, MonotonicNowNs()};
      }
    }
  }
  // This packet's region ends where the next packet starts (or at the end of the file).
  const std::uint64_t region_end =
      next_packet_ + 1 < index_.size() ? index_[next_packet_ + 1].offset_bytes : file_bytes_;
  const std::size_t want =
      static_cast<std::size_t>(std::min<std::uint64_t>(buffer.size(), region_end - next_offset_));
  const ssize_t n = ::pread(fd_, buffer.data(), want, static_cast<off_t>(next_offset_));
  if (n < 0) return Error{"read " + bin_path_ + ": " + std::strerror(errno)};
  if (n == 0) {
    next_offset_ = file_bytes_;  // the file shrank under us
    return ByteRead{ReadStatus::kEndOfStream, 0, MonotonicNowNs()};
  }
  next_offset_ += static_cast<std::uint64_t>(n);
  if (next_offset_ >= region_end) ++next_packet_;
  const std::int64_t stamp_ns =
      clock_.stamps == io::StampMode::kRecorded ? recorded_ns : MonotonicNowNs();
  return ByteRead{ReadStatus::kData, static_cast<std::size_t>(n), stamp_ns};
}

}  // namespace doa::m10p
