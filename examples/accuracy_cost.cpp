// What accuracy costs in time: the critical excavation depth of the one-joint-set slope, where
// Eq. 9 (LEM) is the exact answer, against wall time across the knobs a user can turn: block size,
// depth resolution, convergence tolerance, damping policy, time-step factor, lump-point rule,
// 3D versus plane strain, float versus double. One knob varies at a time from the defaults.
// wall_s is the wall time of the whole critical-depth search (every stage and refinement, not
// the model build) with the threads given by --threads (all cores by default).
//   accuracy_cost [--out DIR] [--threads N] [--quick]      # every knob
//   accuracy_cost --knob block_size_m,tolerance            # some knobs (a long run in parts)
//   accuracy_cost --combine                                # only rebuild CSV, front and PNG
// Each knob's rows go to DIR/parts/<knob>.csv; accuracy_cost.csv, the Pareto front and the PNG
// are rebuilt from all the parts in DIR after every run, so runs in parts add up to the whole.
#include "common/example_support.hpp"

#include "fdem/damping/adaptive_damping.hpp"
#include "fdem/excavation/staged.hpp"
#include "fdem/integrate/density_scaling.hpp"
#include "fdem/lem/plane_failure.hpp"
#include "fdem/parallel/openmp.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using namespace fdem;

namespace {

/// One run's settings; the defaults are the library's defaults for slope studies.
struct knobs {
  double spacing = 2.0;
  double step = 4.0; ///< coarse excavation step [m] (critical_depth_options::step)
  double resolution = 1.0;
  double tolerance = 1e-5;
  double dt_factor = 0.8;
  std::string damping = "local";
  std::string rule = "corner";
  bool three_d = false;
  bool single = false;
  /// Boundary cells clipped to the section (smooth natural face) with the slivers density-scaled
  /// to the median block's step, as the slope examples build their models (slope_support.hpp).
  bool clip = false;
  /// Refinement of the bracket: bisection (< 0) or a march from this many coarse stages back.
  int march_back = -1;
  /// Density scaling quantile (scale_density_to_quantile): < 0 none (0.5 with `clip`); 1 scales
  /// every block to the step of the most compliant one, one time step for all blocks.
  double scale_quantile = -1.0;
};

struct outcome {
  double ds = 0, wall = 0;
  long steps = 0;
  bool found = false;
  std::string reason;
};

/// The slope of the study: alpha 45, theta 65, set-1 joints (c 0.13 MPa, phi 30), the other sets
/// intact rock; the run is long enough (130 m) that the wedge exits on the natural face
/// (triangle, Eq. 9 exact) at the critical depth.
slope_scene study_scene(const knobs& k) {
  slope_scene s;
  s.geometry = {deg(45), 110.0, 90.0, 2.0 * k.spacing, 2.0 * k.spacing};
  s.theta = deg(65);
  s.spacing = {k.spacing, k.spacing, k.spacing};
  s.clip = k.clip;
  return s;
}

template <class Space, class T, class Rule, class Damping>
outcome run(const knobs& k, const Rule& rule, const Damping& damping) {
  auto sm = make_slope_model<Space, T>(study_scene(k), rule);
  dynamic_relaxation<mohr_coulomb_law, Damping> st(mohr_coulomb_law{}, damping);
  critical_depth_options o;
  o.step = k.step;
  o.resolution = k.resolution;
  o.max_depth = 60.0;
  o.relax.tolerance = k.tolerance;
  o.relax.time_step_factor = k.dt_factor;
  o.relax.max_steps = 400000;
  const double q = k.scale_quantile >= 0 ? k.scale_quantile : (k.clip ? 0.5 : -1.0);
  if (q >= 0) o.relax.time_step = scale_density_to_quantile(sm.model, q, k.dt_factor);
  if (k.march_back >= 0) {
    o.refine = critical_depth_options::march;
    o.march_back = k.march_back;
  }
  const example::stopwatch sw;
  const auto r = find_critical_depth(sm, st, o);
  return {r.depth, sw.seconds(), r.steps, r.found, r.reason};
}

template <class Space, class T, class Rule> outcome with_damping(const knobs& k, const Rule& rule) {
  if (k.damping == "viscous") {
    // About critical for the slope's fundamental shear mode (omega ~ pi c_s / 2H, c_s from ks).
    return run<Space, T>(k, rule, viscous_damping::for_mode(75.0, 1.0));
  }
  if (k.damping == "kinetic") return run<Space, T>(k, rule, kinetic_damping{});
  if (k.damping == "adaptive") return run<Space, T>(k, rule, adaptive_damping{});
  if (k.damping == "local_0.5") return run<Space, T>(k, rule, local_damping{0.5});
  return run<Space, T>(k, rule, local_damping{0.8});
}

template <class Space, class T> outcome with_rule(const knobs& k) {
  if (k.rule == "gauss") return with_damping<Space, T>(k, gauss_rule{});
  if (k.rule == "centre") return with_damping<Space, T>(k, centre_rule{});
  return with_damping<Space, T>(k, corner_rule{});
}

outcome evaluate(const knobs& k) {
  if (k.three_d) return with_rule<space_3d, double>(k);
  if (k.single) return with_rule<plane_strain, float>(k);
  return with_rule<plane_strain, double>(k);
}

/// One CSV row, as written and read back.
struct row {
  std::string knob, value;
  double ds = NAN, err = NAN, wall = 0;
  long steps = 0;
};

std::string format(const row& r) {
  std::ostringstream os;
  os << std::setprecision(10) << r.knob << "," << r.value << "," << r.ds << "," << r.err << ","
     << r.wall << "," << r.steps << "\n";
  return os.str();
}

/// The rows of a part file written by format() (header first); none if the file is missing.
std::vector<row> read_part(const std::string& path) {
  std::vector<row> out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line); // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');)
      f.push_back(c);
    if (f.size() != 6) throw std::runtime_error("accuracy_cost: bad row '" + line + "' in " + path);
    out.push_back({f[0], f[1], std::stod(f[2]), std::stod(f[3]), std::stod(f[4]), std::stol(f[5])});
  }
  return out;
}

const char* const header = "knob,value,ds_m,error_pct,wall_s,steps\n";

} // namespace

int main(int argc, char** argv) try {
  // --knob LIST and --combine are this example's own options; the rest are every example's.
  const std::vector<std::string> knob_names{
      "default",     "block_size_m", "block_m_res_0.25", "step_m",    "resolution_m",
      "tolerance",   "damping",      "mass_scaling",     "dt_factor", "lump_rule",
      "block_shape", "refine",       "slope_examples",   "space",     "precision"};
  std::vector<std::string> selected;
  bool combine_only = false;
  CLI::App app("accuracy_cost");
  example::options opt;
  std::string threads = "auto";
  example::add_common_options(app, opt, threads, "accuracy_cost");
  app.add_option("--knob", selected, "comma-separated knobs to run (default: all)")
      ->delimiter(',')
      ->check(example::one_of(knob_names));
  app.add_flag("--combine", combine_only, "only combine the parts already written");
  example::parse_app(app, argc, argv, opt, threads, "accuracy_cost");
  if (opt.threads > 0) parallel::set_threads(opt.threads);
  const knobs base;
  const auto s0 = study_scene(base);
  const double exact =
      lem::critical_depth_triangle(
          s0.theta, {s0.materials[0].cohesion, s0.materials[0].friction_angle}, s0.unit_weight)
          .depth;

  struct trial {
    std::string knob, value;
    knobs k;
  };
  std::vector<trial> trials;
  auto add = [&](std::string knob, std::string value, auto edit) {
    knobs k = base;
    edit(k);
    trials.push_back({std::move(knob), std::move(value), k});
  };
  auto label = [](double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  };
  add("default", "default", [](knobs&) {});
  for (double h : opt.quick ? std::vector<double>{4, 2} : std::vector<double>{4, 2, 1, 0.5})
    if (h != base.spacing) add("block_size_m", label(h), [h](knobs& k) { k.spacing = h; });
  // Smaller blocks with a finer bracket: the error of the blocks without most of the resolution's.
  if (!opt.quick)
    for (double h : {1.0, 0.5})
      add("block_m_res_0.25", label(h), [h](knobs& k) {
        k.spacing = h;
        k.resolution = 0.25;
      });
  // The coarse excavation step: the bracket it finds is then refined to `resolution`.
  for (double d : {2.0, 8.0})
    add("step_m", label(d), [d](knobs& k) { k.step = d; });
  // The refinement resolution: Ds is known to within it.
  for (double r : {4.0, 2.0, 0.5, 0.25})
    add("resolution_m", label(r), [r](knobs& k) { k.resolution = r; });
  for (double t : {1e-3, 1e-4, 1e-6, 1e-7}) {
    if (opt.quick && t < 1e-6) continue;
    add("tolerance", label(t), [t](knobs& k) { k.tolerance = t; });
  }
  // No damping at all is left out: an undamped model never meets the tolerance.
  for (std::string d : {"local_0.5", "viscous", "kinetic", "adaptive"})
    add("damping", d, [d](knobs& k) { k.damping = d; });
  // Mass scaling to one time step for all blocks (legal for statics: the equilibrium has no
  // mass in it), alone and with adaptive damping.
  for (std::string d : {"local", "adaptive"})
    add("mass_scaling", "all_blocks+" + d, [d](knobs& k) {
      k.scale_quantile = 1.0;
      k.damping = d;
    });
  for (double f : {0.5, 0.95, 1.0})
    add("dt_factor", label(f), [f](knobs& k) { k.dt_factor = f; });
  for (std::string r : {"gauss", "centre"})
    add("lump_rule", r, [r](knobs& k) { k.rule = r; });
  // How the model is built and the bracket refined: the slope examples' settings one by one and
  // together (docs/REPRODUCTION.md: clipped cells, density scaling, march from 3 stages back).
  add("block_shape", "clipped+density_scaled", [](knobs& k) { k.clip = true; });
  for (int b : {1, 3})
    add("refine", "march_back_" + std::to_string(b), [b](knobs& k) { k.march_back = b; });
  for (double h : {2.0, 1.0})
    add("slope_examples", "h" + label(h), [h](knobs& k) {
      k.clip = true;
      k.march_back = 3;
      k.spacing = h;
    });
  add("space", "3d_thin_slab", [](knobs& k) { k.three_d = true; });
  // float: in single precision this model's unbalanced-force ratio levels off at ~1e-4 and its
  // kinetic ratio at ~3e-4 (round-off of the force sums), so float runs at looser tolerances.
  for (double t : {1e-4, 1e-3})
    add("precision", "float_tol_" + label(t), [t](knobs& k) {
      k.single = true;
      k.tolerance = t;
    });
  add("precision", "double_tol_1e-4", [](knobs& k) { k.tolerance = 1e-4; });

  std::vector<std::string> order; // the knobs, in the order of the trials
  for (const auto& t : trials)
    if (std::find(order.begin(), order.end(), t.knob) == order.end()) order.push_back(t.knob);
  for (const auto& k : selected)
    if (std::find(order.begin(), order.end(), k) == order.end())
      throw std::invalid_argument("accuracy_cost: unknown knob '" + k + "' (try --help)");
  if (selected.empty() && !combine_only) selected = order;

  const std::string parts = opt.out + "/parts";
  fdem::io::make_directories(parts);
  std::cout << "exact Ds (Eq. 9) = " << exact << " m\n";
  for (const auto& knob : selected) {
    std::string text = header;
    for (const auto& t : trials) {
      if (t.knob != knob) continue;
      const outcome o = evaluate(t.k);
      row r{t.knob, t.value, o.found ? o.ds : NAN, o.found ? 100.0 * (o.ds - exact) / exact : NAN,
            o.wall, o.steps};
      text += format(r);
      std::cout << t.knob << "=" << t.value << ": Ds " << r.ds << " m, error " << r.err << " %, "
                << o.wall << " s, " << o.steps << " steps (" << o.reason << ")" << std::endl;
    }
    fdem::io::write_file_atomic(parts + "/" + knob + ".csv", text);
  }

  // The whole table from every part present, then the front and the plot.
  std::string all_csv = header;
  struct point {
    double wall, err;
    std::string label;
  };
  std::vector<point> pts;
  for (const auto& knob : order)
    for (const auto& r : read_part(parts + "/" + knob + ".csv")) {
      all_csv += format(r);
      if (std::isfinite(r.err)) pts.push_back({r.wall, std::abs(r.err), r.knob + "=" + r.value});
    }
  fdem::io::write_file_atomic(opt.out + "/accuracy_cost.csv", all_csv);

  // Pareto front: no other run is both faster and more accurate.
  std::sort(pts.begin(), pts.end(), [](const point& a, const point& b) { return a.wall < b.wall; });
  double def_err = NAN, def_wall = NAN;
  for (const auto& p : pts)
    if (p.label == "default=default") {
      def_err = p.err;
      def_wall = p.wall;
    }
  std::string front, all;
  double best = 1e300;
  std::cout << "Pareto front (|error| vs wall time):\n";
  // |error| is drawn on a log axis: an exact hit is drawn at 0.01 %.
  auto shown = [](double e) { return std::max(e, 0.01); };
  for (const auto& p : pts) {
    const bool on_front = p.err < best;
    if (on_front) {
      best = p.err;
      front += std::to_string(p.wall) + " " + std::to_string(shown(p.err)) + "\n";
      std::cout << "  " << p.label << ": |error| " << p.err << " %, " << p.wall << " s\n";
    }
    // Labelled: the front, the defaults, and what differs from the defaults in error or (by more
    // than 3x) in time; the cluster at the defaults' error and time is in the CSV.
    const bool labelled = on_front || p.label == "default=default" ||
                          !(std::abs(p.err - def_err) < 0.05) ||
                          !(p.wall < 3 * def_wall && p.wall > def_wall / 3);
    all += std::to_string(p.wall) + " " + std::to_string(shown(p.err)) + " \"" +
           (labelled ? p.label : "") + "\" \"" + p.label + "\"\n";
  }
  fdem::io::write_file_atomic(opt.out + "/pareto.dat", front);
  fdem::io::write_file_atomic(opt.out + "/points.dat", all);
  example::gnuplot(
      opt.out + "/accuracy_cost.gp",
      "set terminal pngcairo noenhanced size 1200,750\nset output '" + opt.out +
          "/accuracy_cost.png'\nset logscale xy\nset grid\nset xlabel 'wall time of the "
          "critical-depth search [s]'\nset ylabel '|Ds - Ds(Eq. 9)| / Ds(Eq. 9) [%]'\n"
          "set title \"fdem accuracy versus time: one-joint-set slope (alpha 45, theta 65), "
          "Ds(Eq. 9) = " +
          label(std::round(exact * 100) / 100) +
          " m; one knob changed from the defaults per point\\n(unlabelled points: the same Ds "
          "as the defaults within 3x their time; runs that found no Ds are in the CSV only)\"\n"
          "set key bottom left\nset xrange [0.2:500]\nset yrange [0.1:500]\nplot '" +
          opt.out + "/pareto.dat' u 1:2 w steps lw 2 lc rgb '#d62728' t 'Pareto front', '" +
          opt.out +
          "/points.dat' u 1:2 w p pt 7 ps 1.2 lc rgb '#1f77b4' t 'runs', '' u 1:2:3 w labels "
          "left offset 0.5,0.5 rotate by 40 font ',8' notitle, '' u (strcol(4) eq "
          "'default=default' ? $1 : NaN):2 w p pt 6 ps 3 lw 2 lc rgb 'black' t 'library "
          "defaults'\n");
  return 0;
} catch (const std::exception& e) {
  std::cerr << e.what() << "\n";
  return 1;
}
