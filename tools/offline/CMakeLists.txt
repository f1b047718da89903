doa_executable(NAME doa-offline SOURCES main.cc offline_options.cc degeneracy_sources.cc
  replay_folder_reader.cc
  DEPS doa::slam doa::slam_toml doa::carmen doa::sim doa::common doa::nn_factor_source doa::mcap_offline doa::command_line fmt::fmt)
