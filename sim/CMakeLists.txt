doa_library(NAME doa_sim
  SOURCES world.cc ray_caster.cc route.cc lidar_model.cc odometry_model.cc degeneracy_label.cc
          scenario.cc scan_odometry_join.cc simulator.cc
          replay_writer.cc replay_reader.cc labels_csv.cc
  PUBLIC_DEPS doa::common doa::m10p doa::can_odom
  DEPS PkgConfig::TOMLPLUSPLUS)
