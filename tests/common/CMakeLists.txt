doa_test(NAME common_test SOURCES pose2d_test.cc tum_trajectory_test.cc comma_list_test.cc DEPS doa::common)
doa_test(NAME command_line_test SOURCES command_line_test.cc DEPS doa::command_line)
