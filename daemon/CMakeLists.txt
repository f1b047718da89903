# doa-slamd: the real-time daemon. doa_daemon_base holds the parts that need no sensor driver
# and no filter (queues, seqlock, odometry ring, control socket, systemd notify, signals,
# health), so they are tested on their own; doa_daemon adds the configuration, the inputs, the
# threads and the I/O loop.
doa_library(NAME doa_daemon_base
  SOURCES odometry_ring.cc sd_notify.cc stop_signals.cc control_protocol.cc command_framer.cc
          control_server.cc
          control_client.cc realtime.cc health.cc
  PUBLIC_DEPS doa::common fmt::fmt Threads::Threads)

add_subdirectory(liveview)
add_subdirectory(record)

doa_library(NAME doa_daemon
  SOURCES config.cc config_table.cc map_store.cc run_store.cc resume_state.cc disk_writer.cc
          replay_meta.cc
          inputs.cc lidar_reader.cc odometry_reader.cc
          slam_worker.cc pose_publisher.cc health_monitor.cc map_saver.cc daemon_startup.cc
          daemon.cc command_line.cc
          liveview/liveview_config.cc record/record_config.cc record/record_setup.cc
  DEPS PkgConfig::TOMLPLUSPLUS spdlog::spdlog ZLIB::ZLIB doa::command_line doa::nn_factor_source
       doa::m10p_io doa::m10p_serial doa::can_odom_io doa::liveview doa::daemon_record
  PUBLIC_DEPS doa::daemon_base doa::slam doa::slam_toml doa::m10p doa::can_odom)

doa_executable(NAME doa-slamd SOURCES main.cc DEPS doa::daemon)
target_compile_definitions(doa-slamd PRIVATE DOA_VERSION="${PROJECT_VERSION}")
doa_executable(NAME doa-slamctl SOURCES slamctl_main.cc DEPS doa::daemon_base doa::command_line)

install(TARGETS doa-slamd doa-slamctl RUNTIME DESTINATION bin COMPONENT daemon)
