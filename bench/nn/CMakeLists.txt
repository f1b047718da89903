# DOA inference benchmarks (ns per call, jitter) and the aarch64 instruction-count probe.
doa_benchmark(NAME nn_bench SOURCES nn_bench.cc DEPS doa::nn doa::common)
doa_executable(NAME doa-nn-instruction-probe SOURCES nn_instruction_probe.cc DEPS doa::nn doa::common)
