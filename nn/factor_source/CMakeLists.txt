# The filter's `network` degeneracy source (slam/degeneracy_source.h) on the DOA engines.
doa_library(NAME doa_nn_factor_source SOURCES network_source.cc
  PUBLIC_DEPS doa::nn doa::slam)
