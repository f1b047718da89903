# doa-slamd: the real-time daemon. doa_daemon_base holds the parts that need no sensor driver
# and no filter (queues, seqlock, odometry ring, control socket, systemd notify, map files,
# health), so they are tested on their own; doa_daemon adds the configuration and the threads.
doa_library(NAME doa_daemon_base
  SOURCES odometry_ring.cc sd_notify.cc stop_signals.cc control_protocol.cc control_server.cc
          control_client.cc map_store.cc realtime.cc health.cc
  PUBLIC_DEPS doa::common fmt::fmt Threads::Threads)
