# nn: engines, weights file, goldens (native and under qemu-aarch64), allocation count, fuzzer.
doa_test(NAME nn_test SOURCES doaw_test.cc engine_test.cc fixed_parity_test.cc golden_test.cc
         normalize_cloud_scale_test.cc
         normalize_minor_axis_test.cc
         test_support.cc
         DEPS doa::nn doa::common)
# Own binary: it replaces the global operator new.
doa_test(NAME nn_alloc_test SOURCES alloc_test.cc test_support.cc DEPS doa::nn_factor_source doa::common)
doa_test(NAME nn_factor_source_test SOURCES factor_source_test.cc test_support.cc
         DEPS doa::nn_factor_source doa::common)
if(DOA_HAVE_TORCH)
  doa_test(NAME nn_golden_regen_test SOURCES golden_regen_test.cc test_support.cc
           DEPS doa::torch_model doa::common)
endif()
doa_fuzzer(NAME nn_doaw_fuzz SOURCES doaw_fuzz.cc DEPS doa::nn)
# The shipped weights' training record against the shipped config (one operating point).
doa_test(NAME nn_operating_point_test SOURCES operating_point_test.cc
         DEPS doa::slam_toml doa::common)
