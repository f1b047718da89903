# LSlidar M10P: the pure protocol library (no system dependencies) and, beside it, the byte
# sources that touch file descriptors and libserialport.
doa_library(NAME doa_m10p
  SOURCES m10p_packet.cc m10p_geometry.cc
  PUBLIC_DEPS doa::common)
