# Emulated-board (hardware-in-the-loop) harness: the probe programs that prove the guest's
# SocketCAN and USB-serial plumbing. The harness itself is tests/board/run-board-test.
doa_executable(NAME doa-board-can-probe SOURCES probes/can_probe.cc)
doa_executable(NAME doa-board-serial-probe SOURCES probes/serial_probe.cc
               DEPS PkgConfig::LIBSERIALPORT ZLIB::ZLIB)
doa_executable(NAME doa-board-can-player SOURCES player/can_player.cc DEPS doa::can_odom)
