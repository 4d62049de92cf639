// Sweeps: points and grids, the progress line, resuming after a stop (no point lost or rerun),
// half rows, stale files, failing points, and rows that do not depend on the thread count or on
// the order points finish in (a cheap synthetic problem, plus two tiny real slopes).
#include "fdem/excavation/staged.hpp"
#include "fdem/sweep/sweep.hpp"
#include "sweep_test_support.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace fdem;
using namespace fdem::sweep;
using Catch::Matchers::Contains;
using namespace sweep_test;

namespace {

sweep_spec cheap_spec(const std::string& csv) {
  sweep_spec s;
  s.name = "cheap";
  s.csv_path = csv;
  s.points = grid({{"a", {1, 2, 3}}, {"b_deg", range(0.0, 7.5, 2.5)}});
  s.result_columns = {"sum", "product", "root"};
  return s;
}

/// Cheap, deterministic, with a point-dependent delay that shuffles the finishing order when
/// points run across threads; counts its calls.
struct cheap_problem {
  std::atomic<int>* calls;
  bool sleep = false;
  std::vector<double> operator()(const point& p, const point_context&) const {
    ++*calls;
    const double a = p.get("a"), b = p.get("b_deg");
    if (sleep)
      std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(7 * a + b) % 5 * 3));
    return {a + b, a * b, std::sqrt(a) / 3.0};
  }
};

sweep_options quiet(parallelism mode = parallelism::inside_points, int threads = 1) {
  sweep_options o;
  o.mode = mode;
  o.threads = threads;
  o.log = nullptr;
  return o;
}

} // namespace

TEST_CASE("grid is row-major, range keeps its end and prints cleanly") {
  const auto r = range(45.0, 70.0, 2.5);
  REQUIRE(r.size() == 11);
  CHECK(format_cell(r.back()) == "70");
  CHECK(format_cell(range(0.0, 0.3, 0.1).back()) == "0.3");
  const auto g = grid({{"x", {1, 2}}, {"y", {10, 20, 30}}});
  REQUIRE(g.size() == 6);
  CHECK(g[0].get("x") == 1);
  CHECK(g[0].get("y") == 10);
  CHECK(g[2].get("y") == 30);
  CHECK(g[3].get("x") == 2);
  CHECK(g[3].get("y") == 10);
  CHECK_THROWS_AS(g[0].get("z"), invalid_parameter);
  CHECK(format_row({1.5, NAN, -0.0, 1e-300}) == "1.5,nan,0,1e-300");
}

TEST_CASE("progress line format") {
  progress p;
  p.name = "fig07";
  p.total = 11;
  p.done = 4;
  p.resumed = 2;
  p.computed = 2;
  p.to_run = 9;
  p.elapsed = 10.0;
  p.last = "alpha_deg=50";
  p.last_seconds = 5.25;
  CHECK(format_progress(p) ==
        "[fig07] 4/11 done (2 resumed), elapsed 10.0 s, left ~35.0 s | alpha_deg=50 in 5.2 s");
  p.failed = 1;
  p.last_failed = true;
  p.elapsed = 150;
  CHECK(format_progress(p) == "[fig07] 4/11 done (2 resumed), 1 failed, elapsed 2 min 30 s, "
                              "left ~5 min 00 s | alpha_deg=50 FAILED after 5.2 s");
  progress fresh;
  fresh.name = "x";
  fresh.total = 3;
  CHECK(format_progress(fresh) == "[x] 0/3 done, elapsed 0.0 s, left ~?");
}

TEST_CASE("a stopped sweep resumes: no finished point lost, none rerun, same final file") {
  temp_dir dir("resume");
  std::atomic<int> calls{0};
  cheap_problem f{&calls};

  const auto ref = run_sweep(cheap_spec(dir.file("ref.csv")), f, quiet());
  REQUIRE(ref.complete);
  REQUIRE(calls == 12);
  const std::string reference = read(dir.file("ref.csv"));
  CHECK(lines(reference) == 13);
  CHECK(reference.rfind("a,b_deg,sum,product,root\n1,0,1,0,0.3333333333\n", 0) == 0);

  // "Kill" after 5 points via the callback, then after 3 more via the limit.
  calls = 0;
  const std::string csv = dir.file("run.csv");
  auto o = quiet();
  o.keep_going = [](const progress& p) { return p.computed < 5; };
  auto r1 = run_sweep(cheap_spec(csv), f, o);
  CHECK(calls == 5);
  CHECK_FALSE(r1.complete);
  CHECK(r1.remaining == 7);
  CHECK(lines(read(csv)) == 6); // header + 5 whole rows
  auto o2 = quiet();
  o2.limit = 3;
  auto r2 = run_sweep(cheap_spec(csv), f, o2);
  CHECK(r2.resumed == 5);
  CHECK(r2.computed == 3);
  CHECK(calls == 8);
  auto r3 = run_sweep(cheap_spec(csv), f, quiet(parallelism::across_points, 2));
  CHECK(r3.resumed == 8);
  CHECK(r3.computed == 4);
  CHECK(calls == 12);
  REQUIRE(r3.complete);
  CHECK(read(csv) == reference);
  CHECK(r3.value(5, "product") == Approx(2 * 2.5));

  // A complete file: nothing to run, nothing changes.
  auto r4 = run_sweep(cheap_spec(csv), f, quiet());
  CHECK(r4.computed == 0);
  CHECK(calls == 12);
  CHECK(read(csv) == reference);
}

TEST_CASE("a half row is ignored, reported, and does not glue onto the next row") {
  temp_dir dir("half");
  std::atomic<int> calls{0};
  cheap_problem f{&calls};
  run_sweep(cheap_spec(dir.file("ref.csv")), f, quiet());
  const std::string reference = read(dir.file("ref.csv"));

  const std::string csv = dir.file("run.csv");
  {
    std::ofstream out(csv, std::ios::binary);
    out << "a,b_deg,sum,product,root\n1,0,1,0,0.3333333333\n1,2.5,3.5,2.5,0.333";
  }
  calls = 0;
  std::ostringstream log;
  auto o = quiet();
  o.log = &log;
  const auto r = run_sweep(cheap_spec(csv), f, o);
  CHECK(r.resumed == 1);
  CHECK(calls == 11);
  REQUIRE(r.complete);
  CHECK(read(csv) == reference);
  REQUIRE_FALSE(r.notes.empty());
  CHECK_THAT(r.notes.front(), Contains("half row") && Contains("1,2.5,3.5,2.5,0.333"));
  CHECK_THAT(log.str(), Contains("note: ignored a half row"));
  CHECK_THAT(log.str(), Contains("[cheap] 12/12 done (1 resumed)"));

  // Every row a run appends is whole: append_line never leaves a row without its newline.
  const std::string text = read(csv);
  CHECK(text.back() == '\n');
}

TEST_CASE("rows do not depend on the thread count or on the finishing order") {
  temp_dir dir("order");
  std::atomic<int> calls{0};
  cheap_problem slow{&calls, true};
  const auto serial = run_sweep(cheap_spec(dir.file("serial.csv")), slow, quiet());
  const auto across =
      run_sweep(cheap_spec(dir.file("across.csv")), slow, quiet(parallelism::across_points, 2));
  CHECK(across.mode == parallelism::across_points);
  CHECK(read(dir.file("serial.csv")) == read(dir.file("across.csv")));
  CHECK(serial.rows == across.rows);
}

TEST_CASE("a cost hint starts the longest points first; the file stays in point order") {
  temp_dir dir("cost");
  std::atomic<int> calls{0};
  cheap_problem f{&calls};
  auto o = quiet();
  std::vector<std::string> order;
  o.keep_going = [&](const progress& p) {
    order.push_back(p.last);
    return true;
  };
  o.cost = [](const point& p) { return p.get("b_deg") * 10 + p.get("a"); };
  const auto r = run_sweep(cheap_spec(dir.file("cost.csv")), f, o);
  REQUIRE(order.size() == 12);
  CHECK(order.front() == "a=3 b_deg=7.5");
  CHECK(order[1] == "a=2 b_deg=7.5");
  CHECK(order.back() == "a=1 b_deg=0");
  run_sweep(cheap_spec(dir.file("plain.csv")), f, quiet());
  CHECK(read(dir.file("cost.csv")) == read(dir.file("plain.csv")));
}

TEST_CASE("the automatic choice and its override") {
  CHECK(choose_parallelism(parallelism::automatic, 11, 2) == parallelism::across_points);
  CHECK(choose_parallelism(parallelism::automatic, 1, 2) == parallelism::inside_points);
  CHECK(choose_parallelism(parallelism::automatic, 11, 1) == parallelism::inside_points);
  CHECK(choose_parallelism(parallelism::inside_points, 11, 2) == parallelism::inside_points);
  CHECK(choose_parallelism(parallelism::across_points, 1, 2) == parallelism::across_points);
  CHECK(parse_parallelism("across") == parallelism::across_points);
  CHECK_THROWS_AS(parse_parallelism("both"), invalid_parameter);
}

TEST_CASE("a file written with other settings or another header is set aside, not resumed") {
  temp_dir dir("stale");
  std::atomic<int> calls{0};
  cheap_problem f{&calls};
  const std::string csv = dir.file("run.csv");
  auto o = quiet();
  o.signature = "resolution=1";
  run_sweep(cheap_spec(csv), f, o);
  CHECK(calls == 12);
  run_sweep(cheap_spec(csv), f, o);
  CHECK(calls == 12);
  o.signature = "resolution=0.5";
  const auto r = run_sweep(cheap_spec(csv), f, o);
  CHECK(calls == 24);
  CHECK(r.resumed == 0);
  CHECK(fs::exists(csv + ".stale"));
  CHECK_THAT(r.notes.front(), Contains("other settings"));

  auto spec = cheap_spec(csv);
  spec.result_columns = {"sum", "product", "cube_root"};
  const auto h = run_sweep(spec, f, o);
  CHECK(h.resumed == 0);
  CHECK_THAT(h.notes.front(), Contains("header"));

  o.fresh = true;
  const auto fresh = run_sweep(spec, f, o);
  CHECK(fresh.resumed == 0);
  CHECK(fresh.computed == 12);
}

TEST_CASE("a point that throws gets no row; the others are kept and a rerun retries it") {
  temp_dir dir("throw");
  const std::string csv = dir.file("run.csv");
  std::atomic<int> calls{0};
  bool broken = true;
  auto f = [&](const point& p, const point_context& ctx) {
    ++calls;
    if (broken && ctx.index == 4) throw std::runtime_error("no convergence");
    return std::vector<double>{p.get("a"), p.get("b_deg"), 0.0};
  };
  const auto r = run_sweep(cheap_spec(csv), f, quiet(parallelism::across_points, 2));
  CHECK(r.failed == 1);
  CHECK(r.remaining == 1);
  CHECK_FALSE(r.complete);
  REQUIRE(r.errors.size() == 1);
  CHECK_THAT(r.errors.front(), Contains("a=2 b_deg=0") && Contains("no convergence"));
  broken = false;
  const auto again = run_sweep(cheap_spec(csv), f, quiet());
  CHECK(again.resumed == 11);
  CHECK(again.computed == 1);
  CHECK(again.complete);
  CHECK(calls == 13);
  // A wrong number of result cells is an error of that point, not a broken file.
  auto bad = [](const point&, const point_context&) { return std::vector<double>{1.0}; };
  const auto b = run_sweep(cheap_spec(dir.file("bad.csv")), bad, quiet());
  CHECK(b.failed == 12);
  CHECK_FALSE(fs::exists(dir.file("bad.csv")));
}

TEST_CASE("invalid sweeps are refused") {
  std::atomic<int> calls{0};
  cheap_problem f{&calls};
  sweep_spec s = cheap_spec("/tmp/unused.csv");
  s.points.push_back(s.points.front());
  CHECK_THROWS_AS(run_sweep(s, f, quiet()), invalid_parameter);
  s = cheap_spec("/tmp/unused.csv");
  s.result_columns = {"a", "x", "y"};
  CHECK_THROWS_AS(run_sweep(s, f, quiet()), invalid_parameter);
  s = cheap_spec("/tmp/unused.csv");
  s.points.back().params.pop_back();
  CHECK_THROWS_AS(run_sweep(s, f, quiet()), invalid_parameter);
  CHECK(calls == 0);
}

TEST_CASE("tiny real slopes: the same rows across points, inside on 1 thread and on 2") {
  temp_dir dir("slope");
  auto ds = [](const point& p, const point_context&) { return tiny_slope_depth(p); };
  auto spec = [&](const std::string& file, std::vector<double> c) {
    sweep_spec s;
    s.name = "tiny";
    s.csv_path = dir.file(file);
    s.points = grid({{"cohesion_mpa", std::move(c)}});
    s.result_columns = {"ds_dem_m", "failed_m", "steps"};
    return s;
  };
  const auto across =
      run_sweep(spec("across.csv", {0.02, 0.03}), ds, quiet(parallelism::across_points, 2));
  const auto inside1 =
      run_sweep(spec("inside1.csv", {0.02, 0.03}), ds, quiet(parallelism::inside_points, 1));
  REQUIRE(across.complete);
  CHECK(read(dir.file("across.csv")) == read(dir.file("inside1.csv")));
  // The numbers themselves belong to the slope tests; here they only must be real results.
  for (std::size_t k = 0; k < 2; ++k) {
    CHECK(across.value(k, "ds_dem_m") >= 0.0);
    CHECK(across.value(k, "steps") > 0);
  }
  // Two threads inside one model (kept to the cheapest point: on a busy core a team of two is
  // slow).
  const auto inside2 =
      run_sweep(spec("inside2.csv", {0.02}), ds, quiet(parallelism::inside_points, 2));
  REQUIRE(inside2.complete);
  CHECK(inside2.rows[0] == across.rows[0]);
}

TEST_CASE("a sweep CSV held by one process is refused to a second one, which writes nothing") {
  temp_dir dir("lock");
  const std::string csv = dir.file("held.csv");
  std::atomic<int> calls{0};
  cheap_problem inner{&calls};
  std::string in_process, other_process;
  int child_status = -1;
  // While the first sweep computes its first point, a second sweep on the same CSV is started
  // in this process and in a forked one: both are refused at once.
  auto holder = [&](const point& p, const point_context& c) {
    if (calls == 0) {
      try {
        run_sweep(cheap_spec(csv), inner, quiet());
      } catch (const io::io_error& e) {
        in_process = e.what();
      }
      const pid_t pid = ::fork();
      if (pid == 0) {
        int code = 1;
        try {
          run_sweep(cheap_spec(csv), inner, quiet());
        } catch (const io::io_error& e) {
          code = std::string(e.what()).find("is in use by another process") != std::string::npos
                     ? 0
                     : 2;
        } catch (...) {
          code = 3;
        }
        ::_exit(code);
      }
      int status = 0;
      ::waitpid(pid, &status, 0);
      child_status = WIFEXITED(status) ? WEXITSTATUS(status) : 100;
    }
    return inner(p, c);
  };
  const auto r = run_sweep(cheap_spec(csv), holder, quiet());
  CHECK(r.complete);
  CHECK(calls == 12); // the refused sweeps computed nothing
  CHECK_THAT(in_process, Contains("the sweep CSV '" + csv + "' is in use by another process (pid " +
                                  std::to_string(::getpid()) + ")"));
  CHECK_THAT(in_process, Contains("holds the lock '" + csv + ".lock'"));
  CHECK(child_status == 0);
  CHECK(lines(read(csv)) == 13); // header + 12 rows: nothing interleaved
  // Released when the sweep returns: a rerun takes the lock and finds every point done.
  CHECK(run_sweep(cheap_spec(csv), inner, quiet()).computed == 0);
}
