doa_benchmark(NAME daemon_queue_bench SOURCES queue_bench.cc DEPS doa::daemon)
