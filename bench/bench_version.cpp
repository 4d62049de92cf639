// Placeholder benchmark so the benchmark target builds; real benchmarks replace it.
#include <fdem/fdem.hpp>

#include <benchmark/benchmark.h>

#include <cstring>

static void BM_version_length(benchmark::State& state) {
  for (auto _ : state) {
    const char* v = fdem::version();
    benchmark::DoNotOptimize(v);
    benchmark::DoNotOptimize(std::strlen(v));
  }
}
BENCHMARK(BM_version_length);

BENCHMARK_MAIN();
