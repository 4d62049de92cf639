// The contact-force loop alone and the whole dynamic-relaxation step (Mohr-Coulomb, local
// damping) on cubic lattices: 3D from ~1k blocks (in cache) to ~64k and ~256k (memory), plane
// strain at 1k, 16k and 256k, double and float, 1 and 2 OpenMP threads.
#include "bench_common.hpp"

#include <cstdlib>
#include <string>

namespace {

using namespace fdem_bench;

/// The kernel's instruction set: FDEM_BENCH_SIMD=scalar|avx2|avx512|best (default: the
/// stepper's own choice, `automatic`, which FDEM_SIMD overrides as in any fdem program).
fdem::simd_isa simd_choice() {
  const char* e = std::getenv("FDEM_BENCH_SIMD");
  const std::string v = e ? e : "automatic";
  for (auto isa :
       {fdem::simd_isa::scalar, fdem::simd_isa::avx2, fdem::simd_isa::avx512, fdem::simd_isa::best})
    if (v == fdem::to_string(isa)) return isa;
  return fdem::simd_isa::automatic;
}

struct lattice_size {
  int nx, ny, nz;
  const char* label;
};

/// The kernel alone: steps_per_call sweeps over the active contacts in one parallel region, a
/// barrier between sweeps, exactly as the stepper's phase 1 shares them out.
template <class Space, class T> void kernel(benchmark::State& state, lattice_size s) {
  auto& m = lattice<Space, T>(s.nx, s.ny, s.nz);
  const int threads = static_cast<int>(state.range(0));
  triad_bandwidth(threads);
  fdem::parallel::set_threads(threads);
  const auto h = m.hot_view();
  const T dt = static_cast<T>(m.stable_time_step(0.8));
  const fdem::mohr_coulomb_law law{};
  const fdem::simd_isa isa = fdem::resolve_simd_isa_for<Space>(simd_choice());
  auto sweep = [&] {
#pragma omp parallel
    for (long k = 0; k < steps_per_call; ++k) {
      int b0, b1;
      fdem::parallel::my_range(h.n_active_contacts, b0, b1);
      fdem::detail::contact_forces_isa<Space>(isa, h, law, dt, b0, b1);
#pragma omp barrier
    }
  };
  sweep();
  long steps = 0;
  const auto t0 = clock::now();
  for (auto _ : state) {
    sweep();
    steps += steps_per_call;
  }
  const double secs = seconds_since(t0);
  counters_for(m, threads, false).set(state, steps, secs);
}

template <class Space, class T> void step(benchmark::State& state, lattice_size s) {
  auto& m = lattice<Space, T>(s.nx, s.ny, s.nz);
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
  st.simd = simd_choice();
  run_steps(state, m, st, static_cast<int>(state.range(0)));
}

template <class Space, class T> void register_all(const char* tname, lattice_size s) {
  const std::string tail = std::string(Space::name) + "/" + tname + "/" + s.label;
  for (auto [name, fn] : {std::pair{"kernel/", &kernel<Space, T>}, {"step/", &step<Space, T>}})
    benchmark::RegisterBenchmark((name + tail).c_str(), fn, s)
        ->ArgName("threads")
        ->Arg(1)
        ->Arg(2)
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
}

} // namespace

int main(int argc, char** argv) {
  const lattice_size sizes_3d[] = {{10, 10, 10, "1k"}, {40, 40, 40, "64k"}, {64, 64, 64, "256k"}};
  const lattice_size sizes_2d[] = {{1, 32, 32, "1k"}, {1, 128, 128, "16k"}, {1, 512, 512, "256k"}};
  // Grouped by model so that each is built once (see lattice()).
  for (const auto& s : sizes_3d) {
    register_all<fdem::space_3d, double>("double", s);
    register_all<fdem::space_3d, float>("float", s);
  }
  for (const auto& s : sizes_2d) {
    register_all<fdem::plane_strain, double>("double", s);
    register_all<fdem::plane_strain, float>("float", s);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
