// Saves the map as a ROS map_server pair (YAML + PGM) so that a crash at any instant leaves a
// loadable map: the PGM goes to a new generation file NAME-<gen>.pgm (temp + fsync + rename),
// then NAME.yaml, which names that file, is replaced the same way. The YAML rename is the
// commit point: before it the previous pair is intact, after it the new one is. Older
// generations are removed after the commit, and orphans of a killed save at the next start.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/pose2d.h"
#include "common/result.h"

namespace doa::daemon {

// An occupancy image in map_server's convention: rows top (max y) first, 0 = occupied,
// 254 = free, 205 = unknown; origin = pose of the lower-left pixel's corner.
struct MapImage {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  double resolution_m = 0.05;
  Pose2D origin;
  std::vector<std::uint8_t> pixels;  // width * height
};

class MapStore {
 public:
  // Maps go to `directory`/`name`.yaml; the next generation continues after the largest one
  // found there. Removes orphaned generations (not named by the YAML) and stale temp files.
  static Result<MapStore> Open(const std::string& directory, const std::string& name);

  // Writes a new generation and commits it; returns the YAML path.
  Result<std::string> Save(const MapImage& image);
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
Result<std::string> SaveMapPair(const std::string& path, const MapImage& image);

// Encodes a binary PGM (P5, maxval 255).
std::string EncodePgm(const MapImage& image);
// The map_server YAML naming `image_file` (relative to the YAML's folder).
std::string FormatMapYaml(const MapImage& image, std::string_view image_file);

// Reads a YAML + PGM pair back and checks that they agree; errors name file and field.
Result<MapImage> LoadMap(const std::string& yaml_path);

}  // namespace doa::daemon
