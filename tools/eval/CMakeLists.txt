# doa-eval: one file per subcommand, listed in main.cc's table.
doa_library(NAME doa_eval_metrics SOURCES relations_metric.cc DEPS fmt::fmt PUBLIC_DEPS doa::common)
doa_executable(NAME doa-eval SOURCES main.cc relations.cc DEPS doa::eval_metrics doa::common)
