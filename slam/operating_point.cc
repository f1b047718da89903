#include "slam/operating_point.h"

#include "common/source_paths.h"
#include "slam/filter_config_toml.h"

namespace doa::slam {

FilterConfig OperatingPoint() {
  FilterConfig c;  // slam_gmapping's defaults, then what the robot changes (config/doa-slamd.toml
                   // says why for each)
  c.linear_update_m = 0.05;
  c.angular_update_rad = 0.05;
  c.no_return_clears = false;
  c.beams.one_per_cell_m = 0.0;
  c.beams.match_beams = 128;
  c.beams.coarse_stride = 4;
  c.beams.coarse_refinements = 4;
  c.beams.likelihood_on_match_beams = true;
  c.beams.thin_rays = true;
  c.fusion = FusionMode::kDegenerateDirection;
  return c;
}

std::string ShippedConfigPath() {
  return std::string(SourceDirectory()) + "/config/doa-slamd.toml";
}

Result<FilterConfig> LoadOperatingPoint(const std::string& path) {
  FilterConfig c;
  if (Status s = LoadFilterConfigFile(path, c); !s.ok()) return s.error();
  return c;
}

}  // namespace doa::slam
