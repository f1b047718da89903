# doa-agent-eval: the DOA agent's evaluation table on the eval-* scenarios (README.md here).
# The summary over seeds is its own library so its test needs neither the simulator nor the filter.
doa_library(NAME doa_agent_eval_summary SOURCES seed_summary.cc DEPS fmt::fmt)
doa_executable(NAME doa-agent-eval SOURCES main.cc agent_eval.cc
  DEPS doa::agent_eval_summary doa::command_line doa::train_env doa::nn_factor_source doa::eval_sim doa::sim
       doa::slam doa::slam_toml fmt::fmt)
