# libFuzzer targets (fuzz preset). Seed corpora: tests/fuzz/corpus/<target name>/ (used by
# toolchain/run-fuzzers). Other modules may add their targets here or in their own folders.
doa_fuzzer(NAME m10p_decoder_fuzz SOURCES m10p_decoder_fuzz.cc DEPS doa::m10p)
doa_fuzzer(NAME candump_reader_fuzz SOURCES candump_reader_fuzz.cc DEPS doa::can_odom)
doa_fuzzer(NAME can_odometry_fuzz SOURCES can_odometry_fuzz.cc DEPS doa::can_odom)
doa_fuzzer(NAME mcap_reader_fuzz SOURCES mcap_reader_fuzz.cc DEPS doa::mcap_robot)
doa_fuzzer(NAME liveview_request_fuzz SOURCES liveview_request_fuzz.cc DEPS doa::liveview_protocol)
# Issue 23: every parser the daemon and its tools read files or clients with.
doa_fuzzer(NAME control_protocol_fuzz SOURCES control_protocol_fuzz.cc DEPS doa::daemon_base)
doa_fuzzer(NAME daemon_config_fuzz SOURCES daemon_config_fuzz.cc DEPS doa::daemon)
doa_fuzzer(NAME replay_meta_fuzz SOURCES replay_meta_fuzz.cc DEPS doa::daemon)
doa_fuzzer(NAME m10p_index_fuzz SOURCES m10p_index_fuzz.cc DEPS doa::m10p)
doa_fuzzer(NAME map_loader_fuzz SOURCES map_loader_fuzz.cc DEPS doa::daemon)
doa_fuzzer(NAME resume_state_fuzz SOURCES resume_state_fuzz.cc DEPS doa::daemon)
doa_fuzzer(NAME tum_reader_fuzz SOURCES tum_reader_fuzz.cc DEPS doa::common)
doa_fuzzer(NAME carmen_reader_fuzz SOURCES carmen_reader_fuzz.cc DEPS doa::carmen)
