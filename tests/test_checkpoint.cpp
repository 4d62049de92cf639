// Crash-safe critical-depth searches: a search killed (SIGKILL) in a child process after some
// finished stages resumes from its checkpoint and ends bitwise equal to an uninterrupted run; a
// checkpoint of another model or settings, of another version, or a damaged one is refused with
// a message naming the file; a finished search's checkpoint returns its result.
#include "checkpoint_scene.hpp"

#include <catch2/catch.hpp>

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

/// Starts checkpoint_child with a checkpoint and a result path, its stdout to `out`.
pid_t spawn(const std::string& ckpt, const std::string& result, const std::string& out) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) ::dup2(fd, 1);
    ::execl(FDEM_CHECKPOINT_CHILD, FDEM_CHECKPOINT_CHILD, ckpt.c_str(), result.c_str(),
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
    return fdem::detail::search_fingerprint(sm, checkpoint_scene::options(),
                                            typeid(checkpoint_scene::stepper).name());
  }();
  const auto payload = fdem::io::read_checkpoint(path, "critical_depth", print);
  if (!payload) return 0;
  fdem::io::byte_reader r(*payload, path);
  r.get<int>();
  for (int k = 0; k < 3; ++k)
    r.get<double>();
  return fdem::detail::get_result(r).stages;
}

} // namespace

TEST_CASE("a critical-depth search killed after 3 stages resumes bitwise equal to one never "
          "interrupted",
          "[checkpoint]") {
  const std::string ref_result = scratch("ref.txt"), ref_ckpt = scratch("ref.ckpt");
  const std::string plain_result = scratch("plain.txt"), log = scratch("log.txt");
  // Uninterrupted, with and without checkpointing: checkpoints change nothing.
  REQUIRE(wait_for(spawn(ref_ckpt, ref_result, log)) == 0);
  REQUIRE(wait_for(spawn("-", plain_result, log)) == 0);
  const std::string reference = slurp(ref_result);
  REQUIRE_FALSE(reference.empty());
  CHECK(slurp(plain_result) == reference);
  const int total = stages_in(ref_ckpt);
  INFO("the uninterrupted search: " << reference);
  REQUIRE(total > 5); // coarse stages and a bisection: a kill after 3 lands mid-search

  const std::string ckpt = scratch("killed.ckpt"), result = scratch("killed.txt");
  const pid_t pid = spawn(ckpt, result, log);
  int seen = 0;
  // Polled every millisecond: the checkpoint is renamed into place whole, so every read sees a
  // complete file; the child is killed while it relaxes its 4th stage (its stepper pauses 5 ms
  // per 20 steps: a stage lasts 10 ms or more).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while ((seen = stages_in(ckpt)) < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ::kill(pid, SIGKILL);
  REQUIRE(wait_for(pid) == 128 + SIGKILL); // killed mid-run, not finished
  const int at_kill = stages_in(ckpt);
  INFO("stages in the checkpoint when killed: " << at_kill << " of " << total);
  REQUIRE(at_kill >= 3);
  REQUIRE(at_kill < total);
  REQUIRE_FALSE(std::ifstream(result)); // the killed run wrote no result

  REQUIRE(wait_for(spawn(ckpt, result, log)) == 0);
  CHECK(slurp(log).find("resumed") != std::string::npos);
  CHECK(slurp(result) == reference);
  CHECK(stages_in(ckpt) == total);
  for (const auto& p : {ref_result, ref_ckpt, plain_result, log, ckpt, result})
    std::remove(p.c_str());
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
                        Contains("belongs to another model, scene or settings"));
  }
  SECTION("other search settings (resolution 0.5 m) are refused") {
    auto o = checkpoint_scene::options(ckpt);
    o.resolution = 0.5;
    auto again = checkpoint_scene::make();
    REQUIRE_THROWS_WITH(fdem::find_critical_depth(again, st, o),
                        Contains("belongs to another model, scene or settings"));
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
                        Contains("has layout version 2, this fdem reads version 1"));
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
