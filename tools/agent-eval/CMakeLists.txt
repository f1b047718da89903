# doa-agent-eval: the DOA agent's evaluation table on the eval-* scenarios (README.md here).
doa_executable(NAME doa-agent-eval SOURCES main.cc agent_eval.cc
  DEPS doa::train_env doa::nn_factor_source doa::eval_sim doa::sim doa::slam fmt::fmt)
