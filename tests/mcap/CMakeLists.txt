doa_test(NAME mcap_format_test SOURCES mcap_format_test.cc DEPS doa::mcap)
