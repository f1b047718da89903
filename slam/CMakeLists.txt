doa_library(NAME doa_slam
  SOURCES beam_selection.cc cloud_statistics.cc degeneracy_source.cc filter_config.cc fusion.cc
          map_export.cc occupancy_grid.cc
          particle_filter.cc particle_update.cc resampling.cc scan_information.cc scan_matcher.cc
          scan_matcher_climb.cc scan_registration.cc trajectory_tree.cc worker_pool.cc
  DEPS fmt::fmt ZLIB::ZLIB
  PUBLIC_DEPS doa::common Eigen3::Eigen Threads::Threads)

# TOML loading of FilterConfig, separate so the filter itself does not depend on toml++; and the
# robot's operating point (config/doa-slamd.toml).
doa_library(NAME doa_slam_toml SOURCES filter_config_toml.cc operating_point.cc
  DEPS fmt::fmt PkgConfig::TOMLPLUSPLUS
  PUBLIC_DEPS doa::slam)
