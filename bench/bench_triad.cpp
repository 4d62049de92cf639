// STREAM-like triad a[i] = b[i] + s c[i] on arrays far larger than cache (3 x 128 MiB), 1 and 2
// OpenMP threads: the memory-bandwidth roofline the step benchmarks are compared against.
#include "bench_common.hpp"

namespace {

using namespace fdem_bench;

void BM_triad(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  fdem::parallel::set_threads(threads);
  const std::ptrdiff_t n = triad_elements;
  std::vector<double> a(static_cast<std::size_t>(n)), b(a.size()), c(a.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) { // first touch by the thread that streams it
    a[static_cast<std::size_t>(i)] = 0.0;
    b[static_cast<std::size_t>(i)] = 1.0;
    c[static_cast<std::size_t>(i)] = 2.0;
  }
  for (auto _ : state) {
    triad(a.data(), b.data(), c.data(), 3.0, n);
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(triad_bytes_per_element * n));
  state.counters["threads"] = threads;
}
BENCHMARK(BM_triad)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(
    benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
