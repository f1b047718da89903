doa_library(NAME doa_sim
  SOURCES world.cc ray_caster.cc route.cc lidar_model.cc odometry_model.cc degeneracy_label.cc
          scenario.cc
  PUBLIC_DEPS doa::common doa::m10p doa::can_odom
  DEPS PkgConfig::TOMLPLUSPLUS)
