// Crash-safe critical-depth and factor-of-safety searches: a search killed (SIGKILL) in a child
// process after some finished stages or trials resumes from its checkpoint and ends bitwise
// equal to an uninterrupted run; a checkpoint of another model, of another version, or a damaged
// one is refused with a message naming the file, and one of other settings (time step,
// tolerance, damping...) names the setting and both values; a finished search's checkpoint
// returns its result.
#include "checkpoint_scene.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using Catch::Matchers::Contains;

namespace {

/// A fresh scratch path under the build's temporary directory.
std::string scratch(const std::string& name) {
  const std::string path = "/tmp/fdem_test_checkpoint_" + std::to_string(::getpid()) + "_" + name;
  std::remove(path.c_str());
  return path;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

/// Starts checkpoint_child on `search` ("depth" or "fos") with a checkpoint and a result path,
/// its stdout to `out`.
pid_t spawn(const char* search, const std::string& ckpt, const std::string& result,
            const std::string& out) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) ::dup2(fd, 1);
    ::execl(FDEM_CHECKPOINT_CHILD, FDEM_CHECKPOINT_CHILD, search, ckpt.c_str(), result.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

/// Waits for the child; its exit status (or 128 + signal).
int wait_for(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// Finished stages recorded in a critical-depth checkpoint of checkpoint_scene's search (0 when
/// there is no file yet).
int stages_in(const std::string& path) {
  static const std::uint64_t print = [] {
    auto sm = checkpoint_scene::make();
    return fdem::detail::search_fingerprint(sm, checkpoint_scene::options());
  }();
  static const fdem::io::run_settings settings =
      fdem::detail::search_settings(checkpoint_scene::options(), checkpoint_scene::stepper{});
  const auto payload = fdem::io::read_checkpoint(path, "critical_depth", settings, print);
  if (!payload) return 0;
  fdem::io::byte_reader r(*payload, path);
  r.get<int>();
  for (int k = 0; k < 3; ++k)
    r.get<double>();
  return fdem::detail::get_result(r).stages;
}

/// Finished trials in a factor-of-safety checkpoint of checkpoint_scene's strength reduction
/// (0 when there is no file yet).
int trials_in(const std::string& path) {
  static const std::uint64_t print = fdem::io::fingerprint(checkpoint_scene::incline());
  static const fdem::io::run_settings settings =
      fdem::detail::fos_settings(checkpoint_scene::fos_options(), {0}, checkpoint_scene::stepper{});
  const auto payload = fdem::io::read_checkpoint(path, "factor_of_safety", settings, print);
  if (!payload) return 0;
  fdem::io::byte_reader r(*payload, path);
  r.get<double>(); // wall seconds so far
  return static_cast<int>(r.get<std::uint64_t>());
}

/// Runs `search` in a child, kills it (SIGKILL) once its checkpoint holds `kill_after` finished
/// stages or trials (`done_in` counts them), resumes it in a second child and checks that the
/// result is bitwise the uninterrupted one's, and that checkpointing changes nothing.
template <class Count> void kill_and_resume(const char* search, int kill_after, Count done_in) {
  const std::string tag = search;
  const std::string ref_result = scratch(tag + "_ref.txt"), ref_ckpt = scratch(tag + "_ref.ckpt");
  const std::string plain_result = scratch(tag + "_plain.txt"), log = scratch(tag + "_log.txt");
  // Uninterrupted, with and without checkpointing: checkpoints change nothing.
  REQUIRE(wait_for(spawn(search, ref_ckpt, ref_result, log)) == 0);
  REQUIRE(wait_for(spawn(search, "-", plain_result, log)) == 0);
  const std::string reference = slurp(ref_result);
  REQUIRE_FALSE(reference.empty());
  CHECK(slurp(plain_result) == reference);
  const int total = done_in(ref_ckpt);
  INFO("the uninterrupted search: " << reference);
  REQUIRE(total > kill_after + 2); // a kill after kill_after lands mid-search

  const std::string ckpt = scratch(tag + "_killed.ckpt"), result = scratch(tag + "_killed.txt");
  const pid_t pid = spawn(search, ckpt, result, log);
  // Polled every millisecond: the checkpoint is renamed into place whole, so every read sees a
  // complete file; the child is killed while it relaxes the next stage or trial (its stepper
  // pauses 5 ms per 20 steps: each lasts 10 ms or more).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (done_in(ckpt) < kill_after && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ::kill(pid, SIGKILL);
  REQUIRE(wait_for(pid) == 128 + SIGKILL); // killed mid-run, not finished
  const int at_kill = done_in(ckpt);
  INFO("finished in the checkpoint when killed: " << at_kill << " of " << total);
  REQUIRE(at_kill >= kill_after);
  REQUIRE(at_kill < total);
  REQUIRE_FALSE(std::ifstream(result)); // the killed run wrote no result

  REQUIRE(wait_for(spawn(search, ckpt, result, log)) == 0);
  CHECK(slurp(log).find("resumed") != std::string::npos);
  CHECK(slurp(result) == reference);
  CHECK(done_in(ckpt) == total);
  for (const auto& p : {ref_result, ref_ckpt, plain_result, log, ckpt, result})
    std::remove(p.c_str());
}

} // namespace

TEST_CASE("a critical-depth search killed after 3 stages resumes bitwise equal to one never "
          "interrupted",
          "[checkpoint]") {
  kill_and_resume("depth", 3, stages_in);
}

TEST_CASE("a factor-of-safety search killed after 3 trials resumes bitwise equal to one never "
          "interrupted",
          "[checkpoint][fos]") {
  kill_and_resume("fos", 3, trials_in);
}

TEST_CASE("checkpoints of another model, settings or version, and damaged ones, are refused; a "
          "finished one returns its result",
          "[checkpoint]") {
  const std::string ckpt = scratch("own.ckpt");
  auto sm = checkpoint_scene::make();
  checkpoint_scene::stepper st;
  const auto first = fdem::find_critical_depth(sm, st, checkpoint_scene::options(ckpt));
  REQUIRE(first.found);
  const std::string good = slurp(ckpt);

  SECTION("a finished search's checkpoint: the same result and final state, no stage rerun") {
    auto again = checkpoint_scene::make();
    const auto r = fdem::find_critical_depth(again, st, checkpoint_scene::options(ckpt));
    CHECK(checkpoint_scene::describe(r, again) == checkpoint_scene::describe(first, sm));
  }
  SECTION("another model (set 1 at 70 deg) is refused, naming the file") {
    auto other = checkpoint_scene::make(70.0);
    REQUIRE_THROWS_WITH(fdem::find_critical_depth(other, st, checkpoint_scene::options(ckpt)),
                        Contains("checkpoint '" + ckpt + "' belongs to another model"));
  }
  SECTION("another material (set 1 cohesion 0.05 MPa) is refused") {
    auto other = checkpoint_scene::make(65.0, 0.05e6);
    REQUIRE_THROWS_WITH(fdem::find_critical_depth(other, st, checkpoint_scene::options(ckpt)),
                        Contains("belongs to another model or scene"));
  }
  SECTION("other search settings (resolution 0.5 m) are refused, naming the setting") {
    auto o = checkpoint_scene::options(ckpt);
    o.resolution = 0.5;
    auto again = checkpoint_scene::make();
    REQUIRE_THROWS_WITH(fdem::find_critical_depth(again, st, o),
                        Contains("checkpoint '" + ckpt +
                                 "' was written with search.resolution = 0.125, this run has "
                                 "search.resolution = 0.5"));
  }
  SECTION("another time step, tolerance or damping is refused, naming the setting") {
    auto o = checkpoint_scene::options(ckpt);
    checkpoint_scene::stepper other = st;
    std::string want;
    SECTION("time step") {
      o.relax.time_step = 1e-5;
      want = "relax.time_step = 0, this run has relax.time_step = 1e-05";
    }
    SECTION("time step factor") {
      o.relax.time_step_factor = 0.5;
      want = "relax.time_step_factor = 0.8, this run has relax.time_step_factor = 0.5";
    }
    SECTION("tolerance") {
      o.relax.tolerance = 1e-6;
      want = "relax.tolerance = 1e-05, this run has relax.tolerance = 1e-06";
    }
    SECTION("local damping coefficient") {
      other.damping.alpha = 0.7;
      want = "damping.alpha = 0.8, this run has damping.alpha = 0.7";
    }
    SECTION("another damping policy") {
      fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::kinetic_damping> kinetic;
      auto again = checkpoint_scene::make();
      REQUIRE_THROWS_WITH(fdem::find_critical_depth(again, kinetic, o),
                          Contains("was written with damping = local, this run has damping = "
                                   "kinetic"));
      return;
    }
    auto again = checkpoint_scene::make();
    REQUIRE_THROWS_WITH(fdem::find_critical_depth(again, other, o),
                        Contains("checkpoint '" + ckpt + "' was written with " + want));
  }
  SECTION("a model already relaxed (another starting state) is refused") {
    auto again = checkpoint_scene::make();
    fdem::relax(st, again.model);
    REQUIRE_THROWS_WITH(fdem::find_critical_depth(again, st, checkpoint_scene::options(ckpt)),
                        Contains("belongs to another model"));
  }
  SECTION("another layout version is refused") {
    std::string bad = good;
    bad[8] = static_cast<char>(bad[8] + 1); // the version follows the 8-byte magic
    fdem::io::write_file_atomic(ckpt, bad);
    auto again = checkpoint_scene::make();
    REQUIRE_THROWS_WITH(fdem::find_critical_depth(again, st, checkpoint_scene::options(ckpt)),
                        Contains("has layout version 4, this fdem reads version 3"));
  }
  SECTION("a file that is not a checkpoint is refused") {
    fdem::io::write_file_atomic(ckpt, "depth,verdict\n0,stable\n");
    auto again = checkpoint_scene::make();
    REQUIRE_THROWS_WITH(fdem::find_critical_depth(again, st, checkpoint_scene::options(ckpt)),
                        Contains("is not an fdem checkpoint"));
  }
  SECTION("a truncated or bit-flipped checkpoint is refused as damaged") {
    for (const std::string& bad :
         {good.substr(0, good.size() / 2), good.substr(0, good.size() - 1),
          good.substr(0, 100) + static_cast<char>(good[100] ^ 1) + good.substr(101)}) {
      fdem::io::write_file_atomic(ckpt, bad);
      auto again = checkpoint_scene::make();
      REQUIRE_THROWS_WITH(fdem::find_critical_depth(again, st, checkpoint_scene::options(ckpt)),
                          Contains("is truncated or corrupt: delete it"));
    }
  }
  std::remove(ckpt.c_str());
}

TEST_CASE("factor-of-safety checkpoints: a finished one returns its result without a trial; "
          "another state, settings or damping are refused, naming what differs",
          "[checkpoint][fos]") {
  const std::string ckpt = scratch("fos.ckpt");
  auto m = checkpoint_scene::incline();
  checkpoint_scene::stepper st;
  const auto first = fdem::factor_of_safety(m, st, checkpoint_scene::fos_options(ckpt));
  REQUIRE(first.found);
  REQUIRE(trials_in(ckpt) == first.trials);

  SECTION("a finished search's checkpoint: the same result, no step run") {
    std::atomic<long> calls{0};
    checkpoint_scene::stepper counting = st;
    counting.calls = &calls;
    auto again = checkpoint_scene::incline();
    const auto r = fdem::factor_of_safety(again, counting, checkpoint_scene::fos_options(ckpt));
    CHECK(checkpoint_scene::describe(r) == checkpoint_scene::describe(first));
    CHECK(calls == 0);
  }
  SECTION("another starting state is refused") {
    auto again = checkpoint_scene::incline();
    again.set_gravity(core_scenes::tilted_gravity(fdem::deg(24)));
    fdem::relax(st, again);
    REQUIRE_THROWS_WITH(fdem::factor_of_safety(again, st, checkpoint_scene::fos_options(ckpt)),
                        Contains("checkpoint '" + ckpt + "' belongs to another model"));
  }
  SECTION("another bracket tolerance is refused, naming it") {
    auto o = checkpoint_scene::fos_options(ckpt);
    o.tolerance = 0.01;
    REQUIRE_THROWS_WITH(fdem::factor_of_safety(m, st, o),
                        Contains("was written with fos.tolerance = 0.02, this run has "
                                 "fos.tolerance = 0.01"));
  }
  SECTION("another trial time step is refused, naming it") {
    auto o = checkpoint_scene::fos_options(ckpt);
    o.relax.time_step = 2e-5;
    REQUIRE_THROWS_WITH(fdem::factor_of_safety(m, st, o),
                        Contains("relax.time_step = 0, this run has relax.time_step = 2e-05"));
  }
  SECTION("another damping coefficient is refused, naming it") {
    checkpoint_scene::stepper other = st;
    other.damping.alpha = 0.5;
    REQUIRE_THROWS_WITH(fdem::factor_of_safety(m, other, checkpoint_scene::fos_options(ckpt)),
                        Contains("damping.alpha = 0.8, this run has damping.alpha = 0.5"));
  }
  SECTION("a strength-reduction checkpoint is not a critical-depth one") {
    auto sm = checkpoint_scene::make();
    REQUIRE_THROWS_WITH(fdem::find_critical_depth(sm, st, checkpoint_scene::options(ckpt)),
                        Contains("is a 'factor_of_safety' checkpoint, not a 'critical_depth' one"));
  }
  std::remove(ckpt.c_str());
}
