# CAN wheel odometry: pure frame codecs, candump log I/O and the integrator; SocketCAN and the
# replay frame source live in a separate library so the codecs have no system dependencies.
doa_library(NAME doa_can_odom
  SOURCES agilex_frames.cc agilex_protocol.cc candump_log.cc wheel_odometry.cc
  PUBLIC_DEPS doa::common)

# Frame sources: the candump replay (files only) and SocketCAN (Linux CAN_RAW, no library).
doa_library(NAME doa_can_odom_io
  SOURCES candump_frame_source.cc socketcan_frame_source.cc
  PUBLIC_DEPS doa::can_odom)
