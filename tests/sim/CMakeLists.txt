doa_test(NAME sim_test
  SOURCES world_test.cc ray_caster_test.cc route_test.cc degeneracy_label_test.cc
          lidar_model_test.cc scenario_test.cc
  DEPS doa::sim)
