# doa_nn: the DOA network engine (float + fixed point) and the .doaw weights file. No libtorch.
doa_library(NAME doa_nn
  SOURCES
    engine/network_weights.cc
    engine/normalize.cc
    engine/float_reference.cc
    engine/float_engine.cc
    engine/quantize.cc
    engine/fixed_engine.cc
    engine/calibrate.cc
    weights/doaw.cc
    weights/network_file.cc
  PUBLIC_DEPS doa::common
  DEPS ZLIB::ZLIB)

# torch_model/ (libtorch model + golden generator), factor_source/ (the filter's `network`
# source) and train/ (the PPO trainer) add their own targets.
doa_add_subdirectories()
