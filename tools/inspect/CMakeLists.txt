# doa-inspect: M10P capture and candump log decoder (library for tests + thin main).
doa_library(NAME doa_inspect
  SOURCES inspect_m10p.cc inspect_candump.cc sample.cc
  PUBLIC_DEPS doa::m10p doa::can_odom)
doa_executable(NAME doa-inspect SOURCES main.cc DEPS doa::inspect doa::command_line)
