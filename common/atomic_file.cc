#include "common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>

namespace doa {
namespace {

Error SystemError(const std::string& what, const std::string& path) {
  return Error{what + " " + path + ": " + std::strerror(errno)};
}

}  // namespace

Status WriteFileAtomically(const std::string& path, std::string_view contents) {
  // A fresh temp file: O_EXCL never opens an existing file and O_NOFOLLOW never follows a
  // symlink planted in its place (the daemon writes where a local client names a file).
  static std::atomic<std::uint32_t> counter{0};
  std::string temp_path;
  int fd = -1;
  for (int attempt = 0; attempt < 64 && fd < 0; ++attempt) {
    temp_path = path + ".tmp." + std::to_string(::getpid()) + "." +
                std::to_string(counter.fetch_add(1, std::memory_order_relaxed));
    fd = ::open(temp_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) return SystemError("cannot create", temp_path);
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const Error error = SystemError("cannot write", temp_path);
      ::close(fd);
      ::unlink(temp_path.c_str());
      return error;
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const Error error = SystemError("cannot fsync", temp_path);
    ::close(fd);
    ::unlink(temp_path.c_str());
    return error;
  }
  ::close(fd);
  if (::rename(temp_path.c_str(), path.c_str()) != 0) {
    const Error error = SystemError("cannot rename onto", path);
    ::unlink(temp_path.c_str());
    return error;
  }
  // The rename is durable only once the directory entry is on disk.
  std::string directory = std::filesystem::path(path).parent_path().string();
  if (directory.empty()) directory = ".";
  const int dir_fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
  return Status::Ok();
}

}  // namespace doa
