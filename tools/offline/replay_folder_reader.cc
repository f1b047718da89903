#include "tools/offline/replay_folder_reader.h"

#include <filesystem>

#include "mcap/robot_log.h"

namespace doa::offline {

bool IsReplayFolder(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_directory(path, ec)) return false;
  for (const char* name : {"meta.txt", "m10p.bin", "m10p.index", "odom.candump"}) {
    if (!std::filesystem::exists(path + "/" + name, ec)) return false;
  }
  return true;
}

Result<LogReader> LogReader::Open(const std::string& path) {
  LogReader reader;
  if (mcap::IsMcapPath(path)) {
    auto recording = mcap::McapLogReader::Open(path);
    if (!recording.ok()) return recording.error();
    reader.mcap_ = std::move(recording.value());
    reader.joined_ = std::make_unique<sim::JoinedScan>();
    return reader;
  }
  if (IsReplayFolder(path)) {
    auto replay = sim::ReplayFolderReader::Open(path);
    if (!replay.ok()) return replay.error();
    reader.replay_ = std::move(replay.value());
    reader.joined_ = std::make_unique<sim::JoinedScan>();
    return reader;
  }
  auto carmen = carmen::CarmenReader::Open(path);
  if (!carmen.ok()) return carmen.error();
  reader.carmen_.emplace(std::move(carmen.value()));
  return reader;
}

Result<bool> LogReader::Next(carmen::LaserReading& out) {
  if (carmen_) return carmen_->Next(out);
  auto next = mcap_ ? mcap_->Next(*joined_) : replay_->Next(*joined_);
  if (!next.ok()) return next.error();
  if (!next.value()) return false;
  out.scan = joined_->scan;
  out.odometry = joined_->odometry_pose;
  out.laser_pose =
      Compose(joined_->odometry_pose, mcap_ ? mcap_->laser_mount() : replay_->laser_mount());
  out.line = ++readings_;
  return true;
}

std::size_t LogReader::stamps_backwards() const {
  // A replay folder's scans come out of the assembler in stamp order.
  return carmen_ ? carmen_->stats().stamps_backwards : 0;
}

}  // namespace doa::offline
