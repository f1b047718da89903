#include "daemon/run_store.h"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <filesystem>

#include "common/atomic_file.h"

namespace doa::daemon {
namespace {

namespace fs = std::filesystem;

// "000042" -> 42; anything else -> nullopt.
std::optional<std::uint64_t> RunIdOf(const std::string& name) {
  if (name.size() != 6) return std::nullopt;
  std::uint64_t id = 0;
  const auto [end, error] = std::from_chars(name.data(), name.data() + name.size(), id);
  if (error != std::errc() || end != name.data() + name.size()) return std::nullopt;
  return id;
}

bool Exists(const std::string& path) {
  struct stat info {};
  return ::lstat(path.c_str(), &info) == 0;
}

}  // namespace

RunStore::RunStore(std::string state_dir, std::vector<std::uint64_t> earlier, std::uint64_t run_id)
    : state_dir_(std::move(state_dir)), earlier_(std::move(earlier)), run_id_(run_id) {
  run_dir_ = RunDir(run_id_);
}

std::string RunStore::RunName(std::uint64_t id) const { return fmt::format("{:06d}", id); }
std::string RunStore::RunDir(std::uint64_t id) const {
  return (fs::path(state_dir_) / "runs" / RunName(id)).string();
}

Result<RunStore> RunStore::Open(const std::string& state_dir) {
  std::error_code error;
  const fs::path runs = fs::path(state_dir) / "runs";
  fs::create_directories(runs, error);
  if (error || !fs::is_directory(runs) || fs::is_symlink(runs)) {
    return Error{fmt::format("cannot use state directory {}: {}", runs.string(),
                             error ? error.message() : "not a plain directory")};
  }
  std::vector<std::uint64_t> earlier;
  for (const fs::directory_entry& entry : fs::directory_iterator(runs, error)) {
    if (!entry.is_directory() || entry.is_symlink()) continue;
    if (auto id = RunIdOf(entry.path().filename().string())) earlier.push_back(*id);
  }
  if (error) return Error{"cannot list " + runs.string() + ": " + error.message()};
  std::sort(earlier.begin(), earlier.end());
  const std::uint64_t id = earlier.empty() ? 1 : earlier.back() + 1;
  if (id > 999'999) return Error{"run numbers exhausted in " + runs.string()};
  RunStore store(state_dir, std::move(earlier), id);
  // mkdir (not create_directories): a folder that exists already belongs to someone else.
  if (::mkdir(store.run_dir_.c_str(), 0750) != 0) {
    return Error{
        fmt::format("cannot create run folder {}: {}", store.run_dir_, std::strerror(errno))};
  }
  // `latest` -> runs/NNNNNN, replaced atomically (a symlink renamed over the old one).
  const std::string link = (fs::path(state_dir) / "latest").string();
  const std::string temp = link + ".tmp." + std::to_string(::getpid());
  ::unlink(temp.c_str());
  if (::symlink(("runs/" + store.RunName(id)).c_str(), temp.c_str()) != 0 ||
      ::rename(temp.c_str(), link.c_str()) != 0) {
    ::unlink(temp.c_str());
    return Error{fmt::format("cannot point {} at run {}: {}", link, store.RunName(id),
                             std::strerror(errno))};
  }
  return store;
}

std::optional<std::uint64_t> RunStore::ResumableRun() const {
  for (auto it = earlier_.rbegin(); it != earlier_.rend(); ++it) {
    const std::string dir = RunDir(*it);
    if (Exists(dir + "/" + kCleanStopFile)) return std::nullopt;
    if (Exists(dir + "/" + kResumeFile)) return *it;
    // A run that crashed before its first save: look at the one before it.
  }
  return std::nullopt;
}

std::size_t RunStore::Prune(std::size_t keep_runs, std::optional<std::uint64_t> keep) {
  std::size_t removed = 0;
  std::size_t remaining = earlier_.size() + 1;  // + this run
  for (std::uint64_t id : earlier_) {
    if (remaining <= keep_runs) break;
    if (keep && *keep == id) continue;
    std::error_code error;
    fs::remove_all(RunDir(id), error);
    if (!error) {
      ++removed;
      --remaining;
    }
  }
  std::erase_if(earlier_, [&](std::uint64_t id) { return !Exists(RunDir(id)); });
  return removed;
}

Status RunStore::MarkCleanStop(const std::string& reason) const {
  return WriteFileAtomically(run_dir_ + "/" + kCleanStopFile, reason + "\n");
}

}  // namespace doa::daemon
