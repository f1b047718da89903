# Emulated-board (hardware-in-the-loop) harness (tests/board/README.md): the probes that prove the
# guest's SocketCAN and USB-serial plumbing, the CAN player that replays odom.candump onto vcan0,
# and the unit tests of the pieces that need no board. The harness itself is run-board-test.
doa_executable(NAME doa-board-can-probe SOURCES probes/can_probe.cc DEPS doa::command_line)
doa_executable(NAME doa-board-serial-probe SOURCES probes/serial_probe.cc
               DEPS PkgConfig::LIBSERIALPORT ZLIB::ZLIB doa::command_line)
doa_executable(NAME doa-board-can-player SOURCES player/can_player.cc DEPS doa::can_odom doa::command_line)
# The HIL stage's --liveview client (a Foxglove WebSocket subscriber for the guest).
doa_executable(NAME doa-board-liveview-probe SOURCES probes/liveview_probe.cc DEPS doa_nlohmann_json doa::command_line)

# The harness's pure Python parts (guest-line parser, pacing, config rewrite, trajectory
# comparison); host-side code, so only in the native build.
if(DOA_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME board_harness_test
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/harness_test.py)
  set_tests_properties(board_harness_test PROPERTIES TIMEOUT 60)
endif()
