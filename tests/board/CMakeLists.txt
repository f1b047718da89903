# Emulated-board (hardware-in-the-loop) harness: the probe programs that prove the guest's
# SocketCAN and USB-serial plumbing. The harness itself is tests/board/run-board-test.
doa_executable(NAME doa-board-can-probe SOURCES probes/can_probe.cc)
doa_executable(NAME doa-board-serial-probe SOURCES probes/serial_probe.cc
               DEPS PkgConfig::LIBSERIALPORT ZLIB::ZLIB)
doa_executable(NAME doa-board-can-player SOURCES player/can_player.cc DEPS doa::can_odom)

# The harness's pure Python parts (guest-line parser, pacing, config rewrite, trajectory
# comparison); host-side code, so only in the native build.
if(DOA_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME board_harness_test
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/harness_test.py)
  set_tests_properties(board_harness_test PROPERTIES TIMEOUT 60)
endif()
