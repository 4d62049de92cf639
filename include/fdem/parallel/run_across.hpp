// Independent jobs (the points of a sweep, the slopes of an example) run across threads, with
// the cores of threads that run out of jobs handed to the jobs still running.
#pragma once

#include "fdem/parallel/openmp.hpp"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace fdem::parallel {

/// Runs job(k) for every k in [0, n) on `threads` threads, each taking the next k when it is
/// done with one: order the jobs longest first. A thread that finds no job left gives its
/// budget (this_thread_budget) to the job still running that was started first (under a
/// longest-first order, the longest), whose stepper regions use the extra threads from their
/// next do_steps call on. So the last, longest job does not end alone on one core while the
/// others idle. With more threads than jobs, job 0 also gets the threads no job took. Results
/// cannot move: the stepper's are the same for any thread count. Each job thread's other parallel
/// regions (model set-up) run on that thread alone. Job exceptions are caught; once every job has
/// run, the one of the lowest k is rethrown. threads <= 1: the jobs run in order on the calling
/// thread, with its OpenMP setting.
template <class Job> void run_across(std::size_t n, int threads, Job&& job) {
  std::vector<std::exception_ptr> errors(n);
  auto run_one = [&](std::size_t k) {
    try {
      job(k);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  };
  const int workers = static_cast<int>(std::min<std::size_t>(n, threads > 1 ? threads : 1));
  if (workers <= 1) {
    for (std::size_t k = 0; k < n; ++k)
      run_one(k);
  } else {
    struct slot {
      std::atomic<int> budget{1};
      std::size_t job = 0; ///< the job it runs (guarded by `hand_over`)
      bool running = false;
    };
    const std::unique_ptr<slot[]> slots(new slot[static_cast<std::size_t>(workers)]);
    std::atomic<std::size_t> next{0};
    std::mutex hand_over;
    // Budget not yet in a running job's hands (guarded by `hand_over`): the cores no worker took
    // (threads > n), kept for job 0, the longest; and a finished thread's budget when no job was
    // registered as running (a job claimed but not yet registered), for the next to register.
    int spare = threads - workers;
    bool spare_for_job0 = spare > 0;
    auto worker = [&](int w) {
      slot& me = slots[static_cast<std::size_t>(w)];
      set_threads(1); // the job's set-up regions: this thread only
      this_thread_budget() = &me.budget;
      for (;;) {
        const std::size_t k = next.fetch_add(1);
        if (k >= n) break;
        {
          const std::lock_guard<std::mutex> g(hand_over);
          me.job = k;
          me.running = true;
          if (k == 0 || !spare_for_job0) {
            me.budget.fetch_add(spare);
            spare = 0;
            spare_for_job0 = false;
          }
        }
        run_one(k);
      }
      const std::lock_guard<std::mutex> g(hand_over);
      me.running = false;
      slot* to = nullptr;
      for (int v = 0; v < workers; ++v) {
        slot& s = slots[static_cast<std::size_t>(v)];
        if (s.running && (to == nullptr || s.job < to->job)) to = &s;
      }
      const int mine = me.budget.exchange(0);
      if (to != nullptr)
        to->budget.fetch_add(mine);
      else
        spare += mine;
      this_thread_budget() = nullptr;
    };
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(workers));
    try {
      for (int w = 0; w < workers; ++w)
        pool.emplace_back(worker, w);
    } catch (const std::system_error&) {
      // No more threads: those started take every job (they draw from `next`); with none, the
      // jobs run in order on this thread with its OpenMP setting, as for threads <= 1.
      if (pool.empty())
        for (std::size_t k = 0; k < n; ++k)
          run_one(k);
    }
    for (auto& t : pool)
      t.join();
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

} // namespace fdem::parallel
