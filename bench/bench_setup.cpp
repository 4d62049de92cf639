// Setup costs: block generation and contact detection (blocks/s) on cubic lattices, 3D and plane
// strain. Both run serially, once per model.
#include "bench_common.hpp"

#include <string>

namespace {

using namespace fdem_bench;

template <class Space> void generation(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int nx = Space::dim == 3 ? n : 1;
  std::size_t blocks = 0;
  for (auto _ : state) {
    auto rm = generate<Space>(nx, n, n);
    blocks = rm.blocks.size();
    benchmark::DoNotOptimize(rm.blocks.data());
  }
  state.counters["blocks"] = static_cast<double>(blocks);
  state.counters["blocks_per_second"] =
      benchmark::Counter(static_cast<double>(blocks) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

template <class Space> void detection(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int nx = Space::dim == 3 ? n : 1;
  const auto rm = generate<Space>(nx, n, n);
  std::size_t contacts = 0;
  for (auto _ : state) {
    const auto patches = fdem::detect_contacts(rm.blocks);
    contacts = patches.size();
    benchmark::DoNotOptimize(patches.data());
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["blocks"] = static_cast<double>(rm.blocks.size());
  state.counters["contacts"] = static_cast<double>(contacts);
  state.counters["blocks_per_second"] =
      benchmark::Counter(static_cast<double>(rm.blocks.size()) * it, benchmark::Counter::kIsRate);
}

/// The model constructor: mass properties, detection, lump points, time-step bounds.
template <class Space> void model_build(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int nx = Space::dim == 3 ? n : 1;
  const auto rm = generate<Space>(nx, n, n);
  for (auto _ : state) {
    fdem::model<Space> m(rm, 2650.0);
    benchmark::DoNotOptimize(m.num_contacts());
  }
  state.counters["blocks_per_second"] = benchmark::Counter(
      static_cast<double>(rm.blocks.size()) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}

// Edge lengths: 3D 10^3 = 1k, 40^3 = 64k blocks; plane strain 32^2 = 1k, 128^2 = 16k, 512^2 = 256k.
BENCHMARK_TEMPLATE(generation, fdem::space_3d)
    ->ArgName("n")
    ->Arg(10)
    ->Arg(40)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(generation, fdem::plane_strain)
    ->ArgName("n")
    ->Arg(32)
    ->Arg(128)
    ->Arg(512)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(detection, fdem::space_3d)
    ->ArgName("n")
    ->Arg(10)
    ->Arg(40)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(detection, fdem::plane_strain)
    ->ArgName("n")
    ->Arg(32)
    ->Arg(128)
    ->Arg(512)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(model_build, fdem::space_3d)
    ->ArgName("n")
    ->Arg(10)
    ->Arg(40)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(model_build, fdem::plane_strain)
    ->ArgName("n")
    ->Arg(32)
    ->Arg(128)
    ->Arg(512)
    ->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
