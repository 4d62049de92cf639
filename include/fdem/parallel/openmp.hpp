// The only place that knows about OpenMP threads: thread counts and a static partition of a
// range, so that loops are written once and run serially when OpenMP is absent.
#pragma once

#include <algorithm>
#include <atomic>

#ifdef _OPENMP
#include <omp.h>
#endif

// FDEM_OMP(parallel for ...) is `#pragma omp parallel for ...` with OpenMP and nothing without it,
// so that serial builds with -Werror=unknown-pragmas stay quiet.
#define FDEM_PRAGMA(x) _Pragma(#x)
#ifdef _OPENMP
#define FDEM_OMP(...) FDEM_PRAGMA(omp __VA_ARGS__)
#else
#define FDEM_OMP(...)
#endif

namespace fdem::parallel {

/// Threads a parallel region started now would use (1 without OpenMP).
inline int max_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Sets the thread count for later parallel regions (no effect without OpenMP).
inline void set_threads(int n) {
#ifdef _OPENMP
  if (n > 0) omp_set_num_threads(n);
#else
  (void)n;
#endif
}

/// The thread budget of this thread: the thread count its stepper regions may use, which a job
/// runner (run_across) raises while a job runs, as its other threads run out of jobs. nullptr
/// (the default): no budget, the OpenMP setting applies.
inline const std::atomic<int>*& this_thread_budget() {
  static thread_local const std::atomic<int>* budget = nullptr;
  return budget;
}

/// Threads for the stepper's next parallel region on this thread: its budget if it has one,
/// else max_threads(). Read at the start of each region, so a budget raised mid-run is used from
/// the next region on (the stepper's results do not depend on the thread count).
inline int region_threads() {
  const std::atomic<int>* b = this_thread_budget();
  return b ? std::max(1, b->load(std::memory_order_relaxed)) : max_threads();
}

inline int thread_id() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

inline int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

/// This thread's share [begin, end) of [0, n) in a static partition over the current team.
inline void my_range(int n, int& begin, int& end) {
  const int t = thread_id(), nt = team_size();
  const long long b = static_cast<long long>(n) * t / nt;
  const long long e = static_cast<long long>(n) * (t + 1) / nt;
  begin = static_cast<int>(b);
  end = static_cast<int>(e);
}

} // namespace fdem::parallel
