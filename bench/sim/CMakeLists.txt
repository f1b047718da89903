doa_benchmark(NAME sim_bench SOURCES sim_bench.cc DEPS doa::sim)
