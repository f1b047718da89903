# nn/train: reward, route pieces, recorded states, environment (no libtorch); the PPO smoke test
# (a few iterations on a tiny room must improve the return; resume reproduces; export parity).
doa_test(NAME train_env_test
  SOURCES reward_test.cc episode_route_test.cc recorded_states_test.cc environment_test.cc
  DEPS doa::train_env)
if(DOA_HAVE_TORCH)
  doa_test(NAME train_smoke_test SOURCES train_smoke_test.cc DEPS doa::train)
endif()
