// What accuracy costs in time: the critical excavation depth of the one-joint-set slope, where
// Eq. 9 (LEM) is the exact answer, against wall time across the knobs a user can turn: block size,
// depth resolution, convergence tolerance, damping policy, time-step factor, lump-point rule,
// 3D versus plane strain, float versus double. One knob varies at a time from the defaults.
#include "common/example_support.hpp"

#include "fdem/excavation/staged.hpp"
#include "fdem/lem/plane_failure.hpp"
#include "fdem/parallel/openmp.hpp"

#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

using namespace fdem;

namespace {

/// One run's settings; the defaults are the library's defaults for slope studies.
struct knobs {
  double spacing = 2.0;
  double resolution = 1.0;
  double tolerance = 1e-5;
  double dt_factor = 0.8;
  std::string damping = "local";
  std::string rule = "corner";
  bool three_d = false;
  bool single = false;
};

struct outcome {
  double ds = 0, wall = 0;
  long steps = 0;
  bool found = false;
};

/// The slope of the study: alpha 45, theta 65, set-1 joints (c 0.13 MPa, phi 30), the other sets
/// intact rock; the run is long enough (130 m) that the wedge exits on the natural face
/// (triangle, Eq. 9 exact) at the critical depth.
slope_scene study_scene(const knobs& k) {
  slope_scene s;
  s.geometry = {deg(45), 110.0, 90.0, 2.0 * k.spacing, 2.0 * k.spacing};
  s.theta = deg(65);
  s.spacing = {k.spacing, k.spacing, k.spacing};
  return s;
}

template <class Space, class T, class Rule, class Damping>
outcome run(const knobs& k, const Rule& rule, const Damping& damping) {
  auto sm = make_slope_model<Space, T>(study_scene(k), rule);
  dynamic_relaxation<mohr_coulomb_law, Damping> st(mohr_coulomb_law{}, damping);
  critical_depth_options o;
  o.step = 4.0;
  o.resolution = k.resolution;
  o.max_depth = 60.0;
  o.relax.tolerance = k.tolerance;
  o.relax.time_step_factor = k.dt_factor;
  o.relax.max_steps = 400000;
  const example::stopwatch sw;
  const auto r = find_critical_depth(sm, st, o);
  return {r.depth, sw.seconds(), r.steps, r.found};
}

template <class Space, class T, class Rule> outcome with_damping(const knobs& k, const Rule& rule) {
  if (k.damping == "viscous") {
    // About critical for the slope's fundamental shear mode (omega ~ pi c_s / 2H, c_s from ks).
    return run<Space, T>(k, rule, viscous_damping::for_mode(75.0, 1.0));
  }
  if (k.damping == "kinetic") return run<Space, T>(k, rule, kinetic_damping{});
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

} // namespace

int main(int argc, char** argv) try {
  const auto opt = example::parse(argc, argv, "accuracy_cost");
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
  add("default", "default", [](knobs&) {});
  for (double h : opt.quick ? std::vector<double>{4, 2} : std::vector<double>{4, 2, 1, 0.5})
    if (h != base.spacing)
      add("block_size_m", std::to_string(h).substr(0, 4), [h](knobs& k) { k.spacing = h; });
  for (double r : {4.0, 2.0, 0.5, 0.25})
    add("resolution_m", std::to_string(r).substr(0, 4), [r](knobs& k) { k.resolution = r; });
  for (double t : {1e-3, 1e-4, 1e-6, 1e-7}) {
    if (opt.quick && t < 1e-6) continue;
    std::ostringstream os;
    os << t;
    add("tolerance", os.str(), [t](knobs& k) { k.tolerance = t; });
  }
  for (std::string d : {"local_0.5", "viscous", "kinetic"})
    add("damping", d, [d](knobs& k) { k.damping = d; });
  for (double f : {0.5, 0.95})
    add("dt_factor", std::to_string(f).substr(0, 4), [f](knobs& k) { k.dt_factor = f; });
  for (std::string r : {"gauss", "centre"})
    add("lump_rule", r, [r](knobs& k) { k.rule = r; });
  add("space", "3d_thin_slab", [](knobs& k) { k.three_d = true; });
  // float cannot resolve an unbalanced-force ratio much below 1e-5 on this model (round-off of
  // the contact-force sums): it runs at 1e-4.
  add("precision", "float_tol_1e-4", [](knobs& k) {
    k.single = true;
    k.tolerance = 1e-4;
  });
  add("precision", "double_tol_1e-4", [](knobs& k) { k.tolerance = 1e-4; });

  example::csv out("knob,value,ds_m,error_pct,wall_s,steps");
  struct point {
    double wall, err;
    std::string label;
  };
  std::vector<point> pts;
  for (const auto& t : trials) {
    const outcome o = evaluate(t.k);
    const double err = o.found ? 100.0 * (o.ds - exact) / exact : NAN;
    out.row(t.knob, t.value, o.ds, err, o.wall, o.steps);
    std::cerr << t.knob << "=" << t.value << ": Ds " << o.ds << " m, error " << err << " %, "
              << o.wall << " s, " << o.steps << " steps\n";
    if (o.found) pts.push_back({o.wall, std::abs(err), t.knob + "=" + t.value});
  }
  out.write(opt.out + "/accuracy_cost.csv");

  // Pareto front: no other run is both faster and more accurate.
  std::sort(pts.begin(), pts.end(), [](const point& a, const point& b) { return a.wall < b.wall; });
  std::string front;
  double best = 1e300;
  std::cout << "Pareto front (|error| vs wall time), exact Ds (Eq. 9) = " << exact << " m:\n";
  for (const auto& p : pts)
    if (p.err < best) {
      best = p.err;
      front += std::to_string(p.wall) + " " + std::to_string(p.err) + "\n";
      std::cout << "  " << p.label << ": |error| " << p.err << " %, " << p.wall << " s\n";
    }
  fdem::io::write_file_atomic(opt.out + "/pareto.dat", front);
  std::string all;
  for (const auto& p : pts)
    all += std::to_string(p.wall) + " " + std::to_string(p.err) + " \"" + p.label + "\"\n";
  fdem::io::write_file_atomic(opt.out + "/points.dat", all);
  example::gnuplot(opt.out + "/accuracy_cost.gp",
                   "set terminal pngcairo size 1100,700\nset output '" + opt.out +
                       "/accuracy_cost.png'\nset logscale x\nset xlabel 'wall time [s]'\n"
                       "set ylabel '|Ds error| vs Eq. 9 [%]'\nset title 'fdem: accuracy versus "
                       "time, one-joint-set slope (alpha 45, theta 65)'\nset key top right\n"
                       "plot '" +
                       opt.out +
                       "/points.dat' u 1:2 w p pt 7 ps 1.2 t 'runs', '' u 1:2:3 "
                       "w labels offset 0,0.8 font ',7' notitle, '" +
                       opt.out + "/pareto.dat' u 1:2 w lp lw 2 t 'Pareto front'\n");
  return 0;
} catch (const std::exception& e) {
  std::cerr << e.what() << "\n";
  return 1;
}
