#include "mcap/reader_input.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

namespace doa::mcap {
namespace {

class SpanInput final : public ReaderInput {
 public:
  explicit SpanInput(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  Result<std::size_t> Read(std::uint8_t* out, std::size_t count) override {
    const std::size_t n = std::min(count, bytes_.size() - position_);
    if (n > 0) std::memcpy(out, bytes_.data() + position_, n);
    position_ += n;
    return n;
  }
  std::uint64_t Remaining() override { return bytes_.size() - position_; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t position_ = 0;
};

class FdInput final : public ReaderInput {
 public:
  FdInput(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  ~FdInput() override { ::close(fd_); }
  FdInput(const FdInput&) = delete;
  FdInput& operator=(const FdInput&) = delete;

  Result<std::size_t> Read(std::uint8_t* out, std::size_t count) override {
    std::size_t done = 0;
    while (done < count) {
      if (begin_ == end_) {
        // Large reads bypass the buffer.
        if (count - done >= buffer_.size()) {
          Result<std::size_t> n = ReadFd(out + done, count - done);
          if (!n.ok()) return n.error();
          if (*n == 0) break;
          done += *n;
          continue;
        }
        Result<std::size_t> n = ReadFd(buffer_.data(), buffer_.size());
        if (!n.ok()) return n.error();
        if (*n == 0) break;
        begin_ = 0;
        end_ = *n;
      }
      const std::size_t n = std::min(count - done, end_ - begin_);
      std::memcpy(out + done, buffer_.data() + begin_, n);
      begin_ += n;
      done += n;
    }
    return done;
  }
  std::uint64_t Remaining() override {
    struct stat info {};
    if (::fstat(fd_, &info) != 0) return 0;
    const auto size = static_cast<std::uint64_t>(info.st_size);
    const std::uint64_t consumed = position_ - (end_ - begin_);
    return size > consumed ? size - consumed : 0;
  }

 private:
  Result<std::size_t> ReadFd(std::uint8_t* out, std::size_t count) {
    for (;;) {
      const ssize_t n = ::read(fd_, out, count);
      if (n >= 0) {
        position_ += static_cast<std::uint64_t>(n);
        return static_cast<std::size_t>(n);
      }
      if (errno != EINTR) return Error{"cannot read " + path_ + ": " + std::strerror(errno)};
    }
  }
  int fd_;
  std::string path_;
  std::vector<std::uint8_t> buffer_ = std::vector<std::uint8_t>(64 * 1024);
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  std::uint64_t position_ = 0;  // of the file descriptor
};

}  // namespace

std::unique_ptr<ReaderInput> MakeFdInput(int fd, std::string path) {
  return std::make_unique<FdInput>(fd, std::move(path));
}

std::unique_ptr<ReaderInput> MakeSpanInput(std::span<const std::uint8_t> bytes) {
  return std::make_unique<SpanInput>(bytes);
}

}  // namespace doa::mcap
