// fdem::parallel::run_across: every job once, failures rethrown after all ran, and the threads
// that run out of jobs handing their budget to the job still running (the stepper then uses it:
// test_determinism, "a thread budget raised between do_steps calls").
#include "fdem/parallel/run_across.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace {

/// Waits until `done()` or `limit` passes; true if done. The limit only guards against a hang:
/// a hand-over takes microseconds.
template <class Done> bool wait_for(Done done, std::chrono::seconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

} // namespace

TEST_CASE("run_across runs every job once, on threads of its own") {
  for (const int threads : {1, 2, 3}) {
    std::vector<std::atomic<int>> runs(7);
    fdem::parallel::run_across(runs.size(), threads, [&](std::size_t k) { ++runs[k]; });
    for (const auto& r : runs)
      CHECK(r.load() == 1);
  }
  // None: nothing runs, nothing throws.
  fdem::parallel::run_across(0, 2, [](std::size_t) { FAIL("no job to run"); });
  // One thread (or one job): in order, on the calling thread, which keeps its OpenMP setting.
  const auto caller = std::this_thread::get_id();
  std::vector<std::size_t> order;
  fdem::parallel::run_across(3, 1, [&](std::size_t k) {
    CHECK(std::this_thread::get_id() == caller);
    CHECK(fdem::parallel::this_thread_budget() == nullptr);
    order.push_back(k);
  });
  CHECK(order == std::vector<std::size_t>{0, 1, 2});
  fdem::parallel::run_across(1, 2,
                             [&](std::size_t) { CHECK(std::this_thread::get_id() == caller); });
}

TEST_CASE("run_across rethrows the failure of the lowest job once every job has run") {
  std::vector<std::atomic<int>> runs(6);
  auto job = [&](std::size_t k) {
    ++runs[k];
    if (k == 4) throw std::runtime_error("job 4");
    if (k == 2) throw std::runtime_error("job 2");
  };
  CHECK_THROWS_WITH(fdem::parallel::run_across(runs.size(), 2, job), "job 2");
  for (const auto& r : runs)
    CHECK(r.load() == 1);
}

TEST_CASE("a thread out of jobs gives its budget to the first job still running") {
  SECTION("2 threads, 3 jobs: job 0 ends with both") {
    std::atomic<int> quick_done{0};
    std::atomic<bool> first_read{false};
    int first = 0, last = 0;
    bool handed = false;
    fdem::parallel::run_across(3, 2, [&](std::size_t k) {
      if (k > 0) {
        // Not done before job 0 has read its budget: else the hand-over could come first.
        CHECK(wait_for([&] { return first_read.load(); }, std::chrono::seconds(20)));
        ++quick_done;
        return;
      }
      first = fdem::parallel::region_threads();
      first_read = true;
      // The other thread takes jobs 1 and 2, finds none left and hands its budget over.
      handed =
          wait_for([&] { return fdem::parallel::region_threads() == 2; }, std::chrono::seconds(20));
      last = fdem::parallel::region_threads();
    });
    CHECK(first == 1);
    CHECK(handed);
    CHECK(last == 2);
    CHECK(quick_done.load() == 2);
  }
  SECTION("3 threads, 2 jobs: the spare thread's core goes to job 0 from the start") {
    int budget0 = 0, budget1 = 0;
    fdem::parallel::run_across(2, 3, [&](std::size_t k) {
      (k == 0 ? budget0 : budget1) = fdem::parallel::region_threads();
    });
    CHECK(budget0 >= 2); // 2, or 3 if job 1 was already done and handed its core over
    CHECK(budget1 >= 1); // 1, or 3 if job 0 was already done when it was read
  }
  SECTION("after the run, the threads' budgets are gone") {
    fdem::parallel::run_across(2, 2, [](std::size_t) {});
    CHECK(fdem::parallel::this_thread_budget() == nullptr);
  }
}
