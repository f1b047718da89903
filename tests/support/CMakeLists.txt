# Helpers shared by the tests and the benchmarks (bench/ links them; neither includes the other's
# files): the synthetic world of wall segments, ray-cast scans and odometry along a path.
# Header-only, and defined whether or not the tests are built.
add_library(doa_test_world INTERFACE)
add_library(doa::test_world ALIAS doa_test_world)
target_include_directories(doa_test_world INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(doa_test_world INTERFACE doa::common)
