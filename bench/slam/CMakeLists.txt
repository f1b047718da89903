# Filter benchmarks (Google Benchmark) and the per-update instruction-count probe; both build
# their scene from the synthetic world of tests/support (doa::test_world).
doa_benchmark(NAME slam_bench SOURCES slam_bench.cc DEPS doa::slam doa::slam_toml doa::test_world)
doa_executable(NAME doa-slam-update-probe SOURCES update_probe.cc DEPS doa::slam doa::slam_toml
               doa::command_line doa::test_world)
