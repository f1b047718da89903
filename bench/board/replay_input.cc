#include "bench/board/replay_input.h"

#include <algorithm>
#include <fstream>

#include "drivers/m10p/m10p_index.h"

namespace doa::board {

Result<ReplayLidar> LoadReplayLidar(const std::string& replay_dir) {
  ReplayLidar lidar;
  const std::string bin_path = replay_dir + "/m10p.bin";
  std::ifstream bin(bin_path, std::ios::binary | std::ios::ate);
  if (!bin) return Error{"cannot open " + bin_path};
  const std::streamsize size = bin.tellg();
  lidar.bytes.resize(static_cast<std::size_t>(std::max<std::streamsize>(size, 0)));
  bin.seekg(0);
  if (!bin.read(reinterpret_cast<char*>(lidar.bytes.data()), size)) {
    return Error{"cannot read " + bin_path};
  }
  auto index = m10p::ReadM10pIndexFile(replay_dir + "/m10p.index");
  if (!index.ok()) return index.error();
  lidar.packets = std::move(index.value());
  if (lidar.packets.empty()) return Error{replay_dir + "/m10p.index: no packets"};
  if (lidar.packets.back().offset_bytes >= lidar.bytes.size()) {
    return Error{replay_dir + "/m10p.index: last offset " +
                 std::to_string(lidar.packets.back().offset_bytes) + " is beyond m10p.bin (" +
                 std::to_string(lidar.bytes.size()) + " bytes)"};
  }
  return lidar;
}

}  // namespace doa::board
