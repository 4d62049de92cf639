# fdem benchmarks: Google Benchmark (Debian 12's libbenchmark-dev 1.7).
find_package(benchmark REQUIRED)

# fdem_add_benchmark(<name> <source>...): a benchmark executable linking fdem::fdem and
# benchmark::benchmark (not benchmark_main: each benchmark has its own main or BENCHMARK_MAIN()).
# Always compiled with release flags (-O3, NDEBUG), whatever CMAKE_BUILD_TYPE is.
function(fdem_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fdem::fdem benchmark::benchmark)
  if(CMAKE_CXX_COMPILER_ID MATCHES "^(GNU|Clang|AppleClang)$")
    target_compile_options(${name} PRIVATE -O3)
  endif()
  target_compile_definitions(${name} PRIVATE NDEBUG)
  fdem_target_warnings(${name})
  fdem_target_native(${name})
endfunction()

# ---- benchmark executables: add one line per benchmark file -------------------------------------
# Run them all with scripts/run_benchmarks.sh (JSON under results/bench/); docs/PERFORMANCE.md.
fdem_add_benchmark(bench_contacts bench_contacts.cpp)
fdem_add_benchmark(bench_triad bench_triad.cpp)
fdem_add_benchmark(bench_setup bench_setup.cpp)
fdem_add_benchmark(bench_effects bench_effects.cpp)
fdem_add_benchmark(bench_vtk bench_vtk.cpp)
fdem_add_benchmark(load_soak load_soak.cpp) # scripts/load_soak.sh: memory and a 10-minute soak
# ---- end of benchmark executables --------------------------------------------------------------
