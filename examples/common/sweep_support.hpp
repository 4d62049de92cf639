// Shared plumbing of the parameter-study examples (Figs. 7-12): sweep options on top of the
// example options, a point's DEM critical depth as a sweep row (with the DEM settings of the other
// slope examples, slope_support.hpp), the resumable sweep run, least-squares lines and Markdown
// tables. Not part of the library.
#pragma once

#include "example_support.hpp"
#include "slope_support.hpp"

#include "fdem/excavation/staged.hpp"
#include "fdem/sweep/shard.hpp"
#include "fdem/sweep/sweep.hpp"
#ifdef FDEM_HAS_MPI
#include "fdem/sweep/mpi_runner.hpp"
#endif
#include "fdem/version.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace example {

/// The example options plus the sweep's: `--parallel auto|across|inside`, `--fresh`,
/// `--resolution R` and `--step S` (depth search [m]), `--spacing S` (block size [m]),
/// `--shard K/N` (run shard K of N into its own CSV), `--merge-shards N` and `--damping
/// local|adaptive`. The DEM settings are those of every slope example (clipped cells, density
/// scaling, the march).
struct sweep_cli {
  options base;
  fdem::sweep::parallelism mode = fdem::sweep::parallelism::automatic;
  bool fresh = false;
  dem_settings dem{};
  bool sharded = false;
  fdem::sweep::shard_id shard{};
  std::size_t merge_shards = 0; ///< > 0: merge that many shard files, then plot
  std::string extra_signature;  ///< an example's own settings that change rows

  /// The settings that change a row: a CSV written under other ones is not resumed.
  std::string signature() const {
    std::ostringstream os;
    os << "fdem " << fdem::version() << "; step " << dem.step << " m; resolution " << dem.resolution
       << " m; spacing " << dem.spacing << " m; clip " << dem.clip << "; density scaling "
       << dem.density_scaling << "; "
       << (dem.march ? "march back " + std::to_string(dem.march_back) : std::string("bisect"))
       << (dem.adaptive_damping ? "; damping adaptive" : "") << extra_signature;
    return os.str();
  }
};

/// The sweep options plus an example's own `extra` ones (listed by --help).
inline sweep_cli parse_sweep_cli(int argc, char** argv, const std::string& name,
                                 const std::vector<extra_option>& extra = {}) {
  sweep_cli c;
  CLI::App app(name, "reruns resume from DIR/" + name + "_points.csv; --fresh starts over");
  std::string threads = "auto", mode = "auto";
  add_common_options(app, c.base, threads, name);
  app.add_option("--parallel", mode, "auto|across|inside: points in parallel or one by one")
      ->check(one_of({"auto", "across", "inside"}));
  app.add_flag("--fresh", c.fresh, "start over instead of resuming the CSV");
  auto* resolution = app.add_option("--resolution", c.dem.resolution,
                                    "m, final depth bracket (default 1; 2 with --quick)")
                         ->check(positive("m"));
  auto* step =
      app.add_option("--step", c.dem.step, "m, coarse stage step (default 4; 8 with --quick)")
          ->check(positive("m"));
  app.add_option("--spacing", c.dem.spacing, "m, joint spacing of every set (default 2)")
      ->check(positive("m"));
  std::string damping = "local";
  app.add_option("--damping", damping, damping_help())->check(one_of({"local", "adaptive"}));
  std::string shard;
  app.add_option("--shard", shard,
                 "K/N: run shard K of N into DIR/" + name +
                     "_points.shard-K-of-N.csv (job arrays; then --merge-shards N)");
  app.add_option("--merge-shards", c.merge_shards,
                 "N: check and merge the N shard files into DIR/" + name + "_points.csv, then plot")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  for (const auto& e : extra)
    app.add_option(e.name, *e.value, e.help)->check(e.allowed);
  app.footer("Under mpirun -np R (an MPI build) the points are shared over the R ranks; rank 0 "
             "writes the CSV, byte for byte a serial run's.");
  parse_app(app, argc, argv, c.base, threads, name);
  if (!shard.empty()) {
    c.shard = fdem::sweep::parse_shard(shard);
    c.sharded = true;
  }
  if (c.sharded && c.merge_shards > 0)
    throw std::invalid_argument(name + ": --shard and --merge-shards exclude each other");
  c.mode = fdem::sweep::parse_parallelism(mode);
  c.dem.adaptive_damping = damping == "adaptive";
  if (c.base.quick) {
    if (!step->count()) c.dem.step = 8.0;
    if (!resolution->count()) c.dem.resolution = 2.0;
  }
  return c;
}

/// The plateau slope of Figs. 10-12 (the paper gives no dimensions): alpha 45 deg, a natural
/// slope 60 m high (run 60 m), a 30 m plateau (Y_L = 90 m), 10 m of base under the toe for the
/// DEM (the LEM of Eqs. 11-13 takes the toe level as z = 0; the base changes no wedge). The
/// Fig. 2 slope (50 m high) never reaches F = 1 at c 0.2 MPa; 60 m puts the LEM minimum at 58 deg.
inline fdem::slope_geometry plateau_geometry() { return {fdem::deg(45), 90.0, 60.0, 10.0, 50.0}; }

/// Result columns of dem_row.
inline std::vector<std::string> dem_columns() {
  return {"ds_dem_m", "failed_dem_m", "deepest_stable_m", "stages", "steps"};
}

/// The DEM critical depth of `s` in plane strain (the scene is uniform along x), vertical
/// column excavation, by `critical_depth` of slope_support.hpp: Ds and the first failed depth
/// (NaN when nothing fails up to the crest), the deepest stable depth, stages and time steps.
/// Ds = 0 when the slope fails unexcavated.
inline std::vector<double> dem_row(const fdem::slope_scene& s, const sweep_cli& c) {
  const auto r = critical_depth(s, c.dem).result;
  return {r.found ? r.depth : NAN, r.found ? r.failed_depth : NAN, r.depth,
          static_cast<double>(r.stages), static_cast<double>(r.steps)};
}

/// The scene of a sweep point: the first `joint_sets` sets are joints (c [MPa], phi [deg], the
/// paper's sigma_t 0.6 MPa), the others intact rock.
inline fdem::slope_scene sweep_scene(const fdem::slope_geometry& g, double theta_deg, double c_mpa,
                                     double phi_deg, int joint_sets, const sweep_cli& c) {
  return scene(g, theta_deg, joint(c_mpa, phi_deg), joint_sets, c.dem);
}

/// Runs (or resumes) the sweep `<out>/<name>_points.csv`, longest points first by `cost`; exits
/// with status 1 when points are still missing (a point threw, or the run was stopped), so that
/// nothing plots half a figure. Under mpirun (an MPI build) the points are shared over the
/// ranks and only rank 0 goes on to write the figure: the other ranks end here. `--shard K/N`
/// runs that shard and ends; `--merge-shards N` merges the shards and goes on.
inline fdem::sweep::sweep_result
run_points(const sweep_cli& c, const std::string& name, std::vector<fdem::sweep::point> points,
           std::vector<std::string> result_columns, const fdem::sweep::problem& f,
           std::function<double(const fdem::sweep::point&)> cost = {}) {
  fdem::sweep::sweep_spec spec{name, c.base.out + "/" + name + "_points.csv", std::move(points),
                               std::move(result_columns)};
  fdem::sweep::sweep_options o;
  o.mode = c.mode;
  o.threads = c.base.threads;
  o.fresh = c.fresh;
  o.signature = c.signature();
  o.cost = cost;
  if (c.merge_shards > 0) {
    fdem::sweep::merge_shards(spec, c.merge_shards, cost, o.signature);
    std::cout << name << ": merged " << c.merge_shards << " shard(s) into " << spec.csv_path
              << "\n";
  }
  const auto run_spec = c.sharded ? fdem::sweep::shard_spec(spec, c.shard, cost) : spec;
#ifdef FDEM_HAS_MPI
  static fdem::sweep::mpi_session mpi; // MPI only under a launcher; finalised at exit
  auto r = fdem::sweep::run_sweep_mpi(run_spec, f, o);
  const bool writer = mpi.rank() == 0;
#else
  auto r = fdem::sweep::run_sweep(run_spec, f, o);
  const bool writer = true;
#endif
  if (!r.complete) {
    if (writer) {
      for (const auto& e : r.errors)
        std::cerr << name << ": " << e << "\n";
      std::cerr << name << ": " << r.remaining << " point(s) without a result; rerun to resume\n";
    }
    std::exit(1);
  }
  if (!writer) std::exit(0);
  std::cout << name << ": " << run_spec.points.size() << " points (" << r.resumed << " resumed, "
            << r.computed << " computed "
            << (r.mode == fdem::sweep::parallelism::across_points ? "across points"
                                                                  : "inside each point")
            << " on " << r.threads << " thread(s)) in "
            << fdem::sweep::format_seconds(r.wall_seconds) << "\n";
  if (c.sharded) {
    std::cout << name << ": shard " << c.shard.index << "/" << c.shard.count << " complete in "
              << run_spec.csv_path << "; when every shard is, run with --merge-shards "
              << c.shard.count << "\n";
    std::exit(0);
  }
  return r;
}

/// y = intercept + slope x by least squares over the finite pairs, with R^2.
struct line_fit {
  double intercept = NAN, slope = NAN, r2 = NAN;
  std::size_t n = 0;
};

inline line_fit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  line_fit f;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    ++f.n;
    sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i], syy += y[i] * y[i];
  }
  if (f.n < 2) return f;
  const double n = static_cast<double>(f.n);
  const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n, cxy = sxy - sx * sy / n;
  if (vx <= 0) return f;
  f.slope = cxy / vx;
  f.intercept = (sy - f.slope * sx) / n;
  f.r2 = vy > 0 ? cxy * cxy / (vx * vy) : 1.0;
  return f;
}

// Tables and number cells: example::text_table, fixed() and percent() (slope_support.hpp).

} // namespace example
