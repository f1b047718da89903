doa_benchmark(NAME m10p_throughput_bench SOURCES m10p_throughput_bench.cc DEPS doa::m10p)
