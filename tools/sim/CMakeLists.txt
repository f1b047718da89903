# doa-sim: simulate a scenario into a replay folder (sim/README.md).
doa_executable(NAME doa-sim SOURCES main.cc DEPS doa::sim doa::common doa::command_line doa::mcap_robot)
