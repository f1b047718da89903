# Sensor driver tests: pure protocol tests first; the I/O tests (pty, pipes, replay, SocketCAN)
# and the doa-inspect checks follow.
doa_test(NAME m10p_protocol_test
  SOURCES m10p_packet_test.cc m10p_geometry_test.cc m10p_index_test.cc
  DEPS doa::m10p)
doa_test(NAME can_odom_protocol_test
  SOURCES agilex_frames_test.cc candump_log_test.cc wheel_odometry_test.cc
  DEPS doa::can_odom)
doa_test(NAME m10p_decoder_test
  SOURCES m10p_parser_test.cc scan_assembler_test.cc
  DEPS doa::m10p)
doa_test(NAME m10p_sources_test
  SOURCES byte_sources_test.cc replay_byte_source_test.cc
  DEPS doa::m10p_io doa::m10p_serial Threads::Threads)
doa_test(NAME can_odom_sources_test
  SOURCES can_sources_test.cc
  DEPS doa::can_odom_io Threads::Threads)
