# LSlidar M10P: the pure protocol library (no system dependencies) and, beside it, the byte
# sources that touch file descriptors and libserialport.
doa_library(NAME doa_m10p
  SOURCES m10p_packet.cc m10p_geometry.cc m10p_parser.cc scan_assembler.cc m10p_decoder.cc
          backlog_restamper.cc
          m10p_stream_writer.cc m10p_index.cc
  PUBLIC_DEPS doa::common)

# Byte sources over file descriptors (pipe, pty, file) and the replay folder: POSIX only.
doa_library(NAME doa_m10p_io
  SOURCES fd_byte_source.cc replay_byte_source.cc
  PUBLIC_DEPS doa::m10p)

# The robot's serial port through libserialport.
doa_library(NAME doa_m10p_serial
  SOURCES serial_byte_source.cc
  PUBLIC_DEPS doa::m10p
  DEPS PkgConfig::LIBSERIALPORT)
