// Saves the map as a ROS map_server pair (YAML + PGM) so that a crash at any instant leaves a
// loadable map: the PGM goes to a new generation file NAME-<gen>.pgm (temp + fsync + rename),
// then NAME.yaml, which names that file, is replaced the same way. The YAML rename is the
// commit point: before it the previous pair is intact, after it the new one is. Older
// generations are removed after the commit, and orphans of a killed save at the next start.
// The image and its encoding are the filter's (slam/map_export.h).
#pragma once

#include <cstdint>
#include <string>

#include "common/result.h"
#include "slam/map_export.h"

namespace doa::daemon {

class MapStore {
 public:
  // Maps go to `directory`/`name`.yaml; the next generation continues after the largest one
  // found there. Removes orphaned generations (not named by the YAML) and stale temp files.
  static Result<MapStore> Open(const std::string& directory, const std::string& name);

  // Writes a new generation and commits it; returns the YAML path.
  Result<std::string> Save(const slam::MapImage& image);
  const std::string& yaml_path() const { return yaml_path_; }
  std::uint64_t generation() const { return generation_; }

 private:
  MapStore(std::string directory, std::string name, std::uint64_t generation);
  std::string directory_;
  std::string name_;
  std::string yaml_path_;
  std::uint64_t generation_;
};

// One-shot save of a pair at an explicit place (doa-slamctl save-map PATH): PATH.pgm then
// PATH.yaml, both atomically; ".yaml" on PATH is optional.
Result<std::string> SaveMapPair(const std::string& path, const slam::MapImage& image);

// Reads a YAML + PGM pair back and checks that they agree; errors name file and field.
Result<slam::MapImage> LoadMap(const std::string& yaml_path);

}  // namespace doa::daemon
