doa_library(NAME doa_common SOURCES atomic_file.cc tum_trajectory.cc)
