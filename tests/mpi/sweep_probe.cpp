// A small sweep for the MPI tests, run serially or under mpirun: synthetic points (a delay that
// grows with the point's cost, so the ranks finish out of order) or tiny real slopes (critical
// depths of an 80-block slope over cohesion). Writes --csv; --kill-after K makes rank 0 kill
// itself (SIGKILL, nothing flushed or cleaned up) once K rows of this run are in the file.
#include "../sweep_test_support.hpp"
#include "fdem/sweep/mpi_runner.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <string>
#include <thread>

using namespace fdem;
using namespace fdem::sweep;

int main(int argc, char** argv) try {
  mpi_session mpi;
  std::string csv, mode = "synthetic";
  std::size_t kill_after = 0;
  int threads = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--csv")
      csv = v;
    else if (a == "--mode")
      mode = v;
    else if (a == "--kill-after")
      kill_after = std::stoul(v);
    else if (a == "--threads")
      threads = std::stoi(v);
    else
      throw std::invalid_argument("sweep_probe: unknown option " + a);
  }
  sweep_spec spec;
  spec.name = "probe";
  spec.csv_path = csv;
  problem f;
  if (mode == "synthetic") {
    spec.points = grid({{"a", range(1, 4, 1)}, {"b_deg", range(0.0, 25, 2.5)}});
    spec.result_columns = {"sum", "product", "root", "rank_independent"};
    f = [](const point& p, const point_context& ctx) {
      const double a = p.get("a"), b = p.get("b_deg");
      std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(a * 5 + b)));
      return std::vector<double>{a + b, a * b, std::sqrt(a) / 3.0,
                                 static_cast<double>(ctx.index) / 7.0};
    };
  } else if (mode == "slope") {
    spec.points = grid({{"cohesion_mpa", {0.02, 0.025, 0.03, 0.035}}});
    spec.result_columns = {"ds_dem_m", "failed_m", "steps"};
    f = [](const point& p, const point_context&) { return sweep_test::tiny_slope_depth(p); };
  } else {
    throw std::invalid_argument("sweep_probe: --mode " + mode + " must be synthetic or slope");
  }
  sweep_options o;
  o.threads = threads;
  o.log = nullptr;
  o.signature = "probe " + mode;
  o.cost = [](const point& p) { return p.params.front().value + p.params.back().value; };
  if (kill_after > 0)
    o.keep_going = [kill_after](const progress& pr) {
      if (pr.computed >= kill_after) std::raise(SIGKILL);
      return true;
    };
  const auto r = run_sweep_mpi(spec, f, o);
  if (mpi.rank() == 0)
    std::cout << "probe: ranks " << mpi.size() << ", resumed " << r.resumed << ", computed "
              << r.computed << ", complete " << r.complete << ", " << r.wall_seconds << " s\n";
  return r.complete ? 0 : 1;
} catch (const std::exception& e) {
  std::cerr << e.what() << "\n";
  return 2;
}
