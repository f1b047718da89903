# doa-mcap: info on and conversion to recordings (mcap/README.md).
doa_executable(NAME doa-mcap SOURCES main.cc DEPS doa::mcap_robot doa::command_line)
