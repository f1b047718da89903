doa_test(NAME slam_test
  SOURCES occupancy_grid_test.cc scan_matcher_test.cc resampling_test.cc particle_filter_test.cc
  DEPS doa::slam doa::common)
