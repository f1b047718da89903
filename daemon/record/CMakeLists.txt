# The [record] recorder: MCAP recordings of the inputs (raw bytes, CAN frames) and outputs.
doa_library(NAME doa_daemon_record SOURCES recorder.cc recording_sources.cc
  PUBLIC_DEPS doa::daemon_base doa::mcap_robot doa::m10p doa::can_odom
  DEPS fmt::fmt spdlog::spdlog)
