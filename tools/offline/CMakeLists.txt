doa_executable(NAME doa-offline SOURCES main.cc offline_options.cc degeneracy_sources.cc
  DEPS doa::slam doa::slam_toml doa::carmen doa::common doa::nn_factor_source fmt::fmt)
