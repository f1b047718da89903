# Sensor driver tests: pure protocol tests first; the I/O tests (pty, pipes, replay, SocketCAN)
# and the doa-inspect checks follow.
doa_test(NAME m10p_protocol_test
  SOURCES m10p_packet_test.cc m10p_geometry_test.cc m10p_index_test.cc
  DEPS doa::m10p)
doa_test(NAME can_odom_protocol_test
  SOURCES agilex_frames_test.cc candump_log_test.cc wheel_odometry_test.cc
  DEPS doa::can_odom)
doa_test(NAME m10p_decoder_test
  SOURCES m10p_parser_test.cc scan_assembler_test.cc backlog_restamper_test.cc
  DEPS doa::m10p)
doa_test(NAME m10p_sources_test
  SOURCES byte_sources_test.cc replay_byte_source_test.cc
  DEPS doa::m10p_io doa::m10p_serial Threads::Threads)
doa_test(NAME can_odom_sources_test
  SOURCES can_sources_test.cc
  DEPS doa::can_odom_io Threads::Threads)
doa_test(NAME inspect_test SOURCES inspect_test.cc DEPS doa::inspect doa::common)

# The doa-inspect binary on the committed samples: the last line is the machine-readable summary.
if(DOA_BUILD_TESTS AND TARGET doa-inspect)
  set(samples ${PROJECT_SOURCE_DIR}/tools/inspect/samples)
  add_test(NAME doa_inspect_m10p_cli COMMAND doa-inspect m10p ${samples}/m10p.bin)
  set_tests_properties(doa_inspect_m10p_cli PROPERTIES PASS_REGULAR_EXPRESSION
    "\nscans=2 points=3334 valid_points=3228 resyncs=0 bad_length=0 bad_tail=0\n$")
  add_test(NAME doa_inspect_candump_cli COMMAND doa-inspect candump ${samples}/odom.candump)
  set_tests_properties(doa_inspect_candump_cli PROPERTIES PASS_REGULAR_EXPRESSION
    "\nframes=334 odom_frames=151 unknown=1 final_x_m=0.300000 final_y_m=0.000000 final_yaw_rad=1.572000\n$")
endif()
doa_test(NAME m10p_allocation_test SOURCES decoder_allocation_test.cc DEPS doa::m10p)
