# Filter benchmarks (Google Benchmark) and the per-update instruction-count probe.
doa_benchmark(NAME slam_bench SOURCES slam_bench.cc DEPS doa::slam doa::slam_toml)
doa_executable(NAME doa-slam-update-probe SOURCES update_probe.cc DEPS doa::slam doa::slam_toml
               doa::command_line)
