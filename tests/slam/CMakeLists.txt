doa_test(NAME slam_test
  SOURCES occupancy_grid_test.cc scan_matcher_test.cc resampling_test.cc particle_filter_test.cc
          carmen_reader_test.cc tools_test.cc score_kernel_test.cc cloud_statistics_test.cc
          beam_selection_test.cc fusion_test.cc
  DEPS doa::slam doa::slam_toml doa::carmen doa::eval_metrics doa::common doa::test_world
       ZLIB::ZLIB
  TIMEOUT 300)
