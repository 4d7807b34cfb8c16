// Entry point of sunshift_bench (see README "Benchmarks").
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
