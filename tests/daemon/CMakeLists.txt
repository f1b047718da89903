doa_test(NAME daemon_queue_test SOURCES spsc_queue_test.cc seqlock_test.cc DEPS doa::daemon_base)
doa_test(NAME daemon_base_test
  SOURCES odometry_ring_test.cc control_protocol_test.cc control_socket_test.cc
          sd_notify_test.cc stop_signals_test.cc health_test.cc
  DEPS doa::daemon_base)
doa_test(NAME daemon_config_test SOURCES config_test.cc map_store_test.cc run_store_test.cc
          replay_meta_test.cc
  DEPS doa::daemon)
# The I/O thread's parts: pose stream, health and watchdog, map saves.
doa_test(NAME daemon_io_parts_test
  SOURCES pose_publisher_test.cc health_monitor_test.cc map_saver_test.cc
  DEPS doa::daemon)

# End-to-end: the daemon forked on tiny replay folders written with the drivers' encoders.
doa_library(NAME doa_daemon_test_support SOURCES replay_fixture.cc daemon_harness.cc
  DEPS GTest::gtest PUBLIC_DEPS doa::daemon doa::m10p doa::can_odom)
doa_test(NAME daemon_replay_test SOURCES daemon_replay_test.cc
  DEPS doa::daemon_test_support doa::m10p_io doa::sim fmt::fmt)
doa_test(NAME daemon_fault_test SOURCES daemon_fault_test.cc
  DEPS doa::daemon_test_support doa::m10p_io fmt::fmt)
# The fault test also drives the real doa-slamctl binary (under the emulator when cross-built).
if(TARGET daemon_fault_test)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " slamctl_emulator)
  target_compile_definitions(daemon_fault_test PRIVATE
    DOA_SLAMCTL_COMMAND="${slamctl_emulator} $<TARGET_FILE:doa-slamctl>")
  add_dependencies(daemon_fault_test doa-slamctl)
endif()
doa_test(NAME daemon_firmware_test SOURCES firmware_test.cc DEPS doa::common)
# The pty replay plays the lidar in real time: beside other emulated tests the qemu-user daemon
# falls behind (25 of 36 revolutions in a parallel ctest run, 31-35 alone), so it runs alone.

doa_test(NAME daemon_resume_test SOURCES daemon_resume_test.cc
  DEPS doa::daemon_test_support fmt::fmt)
# The unit's hardening: systemd-analyze security exposure <= 2.5, verify silent.
if(TARGET doa-slamd AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME daemon_unit_security_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-unit-security
            ${PROJECT_SOURCE_DIR}/systemd/doa-slamd.service $<TARGET_FILE:doa-slamd>)
  set_tests_properties(daemon_unit_security_test PROPERTIES SKIP_RETURN_CODE 77)
endif()
doa_test(NAME daemon_fault_matrix_test SOURCES daemon_fault_matrix_test.cc
  DEPS doa::daemon_test_support fmt::fmt)
# The fault tests replay in real time too: alone as well.
if(TEST daemon_replay_test)  # not defined in builds without tests (the fuzz preset)
  set_tests_properties(daemon_replay_test daemon_fault_test daemon_fault_matrix_test
                       daemon_resume_test PROPERTIES RUN_SERIAL TRUE)
  # Under qemu-aarch64 the filter is 10-20x slower: rows whose point is that the real-time
  # daemon loses no scan report the loss instead of failing on the emulator's speed.
  if(CMAKE_CROSSCOMPILING)
    set_tests_properties(daemon_fault_matrix_test PROPERTIES ENVIRONMENT DOA_TEST_EMULATED=1)
  endif()
endif()
# The live view without a browser (protocol, grid, config, the server with raw TCP clients).
doa_test(NAME daemon_liveview_test SOURCES liveview_test.cc
  DEPS doa::daemon doa::liveview doa_nlohmann_json)
# [record]: rotation, disk bound, replay of a recording, SIGTERM / SIGKILL.
doa_test(NAME daemon_record_test SOURCES record_test.cc
  DEPS doa::daemon_test_support doa::daemon_record doa::mcap_offline doa::sim fmt::fmt)
