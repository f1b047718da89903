# nn/train: the PPO trainer of the DOA agent (nn/train/README.md).
# doa_train_env: the environment and reward (simulator + filter, no libtorch), also used by
# tools/agent-eval; doa_train: PPO, transfer learning, export (libtorch, native only).
doa_library(NAME doa_train_env
  SOURCES reward.cc episode_route.cc environment.cc recorded_states.cc reward_check.cc
  PUBLIC_DEPS doa::sim doa::slam doa::slam_toml doa::nn
  DEPS fmt::fmt)

if(NOT DOA_HAVE_TORCH)
  return()
endif()
doa_library(NAME doa_train
  SOURCES rollout.cc ppo.cc trainer.cc export.cc train_options.cc train_recipe.cc
          separability_probe.cc
  PUBLIC_DEPS doa::train_env doa::torch_model doa::command_line
  DEPS fmt::fmt PkgConfig::TOMLPLUSPLUS)
doa_executable(NAME doa-train SOURCES doa_train_main.cc DEPS doa::train doa::command_line fmt::fmt)
