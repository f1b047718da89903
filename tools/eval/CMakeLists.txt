# doa-eval: one file per subcommand, listed in main.cc's table.
doa_library(NAME doa_eval_metrics SOURCES relations_metric.cc DEPS fmt::fmt PUBLIC_DEPS doa::common)
# ate and detection (the simulator's evaluation, tools/eval/ate*.cc, detection*.cc).
doa_library(NAME doa_eval_sim SOURCES ate_metric.cc detection_metric.cc PUBLIC_DEPS doa::common
  DEPS doa::sim)
doa_executable(NAME doa-eval SOURCES main.cc relations.cc ate.cc detection.cc
  DEPS doa::eval_metrics doa::eval_sim doa::sim doa::common doa::command_line)
