// Saves the map as a ROS map_server pair (YAML + PGM) so that a crash at any instant leaves a
// loadable map: the PGM goes to a new generation file NAME-<gen>.pgm (temp + fsync + rename),
// then NAME.yaml, which names that file, is replaced the same way. The YAML rename is the
// commit point: before it the previous pair is intact, after it the new one is. Older
// generations are removed after the commit, and orphans of a killed save at the next start.
// The image and its encoding are the filter's (slam/map_export.h).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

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

// Where `save-map PATH` may write: PATH relative to the state directory (or absolute inside
// it), made of plain names ([A-Za-z0-9_.-], not starting with '.'), in a directory that exists
// and is reached without symlinks. Returns the stem (".yaml" removed) or an error for the client.
Result<std::string> ResolveSaveMapPath(const std::string& state_dir, const std::string& path);

// Parses a map YAML's text (the fields LoadMap needs); errors name `source` and the line.
struct MapYamlFields {
  std::string image;
  double resolution_m = 0.0;
  double origin_x_m = 0.0;
  double origin_y_m = 0.0;
};
Result<MapYamlFields> ParseMapYaml(std::string_view text, const std::string& source);
// Decodes a binary PGM (P5, maxval 255) of at most 65536 × 65536 pixels.
Result<slam::MapImage> DecodePgm(std::string_view bytes, const std::string& source);

// Reads a YAML + PGM pair back and checks that they agree; errors name file and field.
Result<slam::MapImage> LoadMap(const std::string& yaml_path);

}  // namespace doa::daemon
