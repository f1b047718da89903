# DOA inference benchmarks (ns per call, jitter) and the aarch64 instruction-count probe.
doa_benchmark(NAME nn_bench SOURCES nn_bench.cc DEPS doa::nn doa::common)
doa_executable(NAME doa-nn-instruction-probe SOURCES nn_instruction_probe.cc DEPS doa::nn doa::common
               doa::command_line)
# Where the fixed engine's error comes from on recorded states (nn/README.md, "Fixed-point parity").
doa_executable(NAME doa-nn-parity-probe SOURCES parity_probe.cc DEPS doa::train_env doa::nn
               doa::command_line)
