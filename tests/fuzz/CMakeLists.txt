# libFuzzer targets (fuzz preset). Seed corpora: tests/fuzz/corpus/<target name>/ (used by
# toolchain/run-fuzzers). Other modules may add their targets here or in their own folders.
doa_fuzzer(NAME m10p_decoder_fuzz SOURCES m10p_decoder_fuzz.cc DEPS doa::m10p)
doa_fuzzer(NAME candump_reader_fuzz SOURCES candump_reader_fuzz.cc DEPS doa::can_odom)
doa_fuzzer(NAME can_odometry_fuzz SOURCES can_odometry_fuzz.cc DEPS doa::can_odom)
doa_fuzzer(NAME mcap_reader_fuzz SOURCES mcap_reader_fuzz.cc DEPS doa::mcap_robot)
doa_fuzzer(NAME liveview_request_fuzz SOURCES liveview_request_fuzz.cc DEPS doa::liveview_protocol)
