// Beyond the paper: the factor of safety F(D) of the cut at each depth, by DEM strength reduction
// (fdem::factor_of_safety from each stage's equilibrium) beside the LEM's Eq. 8, for Table 1's
// joint (c 0.2 MPa, phi 30 deg) at theta 60-75 deg, with three sets of joints (Table 1) and with
// one (set 1 the joint, sets 2 and 3 intact rock). Stages every 4 m until the first that fails;
// that stage's F (< 1) comes from its start (the cut made, not yet relaxed). Three sets also get
// the depths of Table 1 (the paper's DEM depth and fdem's), each a branch off the 4 m path.
// One set also gets the like-for-like comparison with Eq. 8 (--toe, on by default): at each
// depth a fresh model whose set-1 lattice is shifted so that one plane passes through that cut's
// toe (the plane Eq. 8 assumes), excavated along the same stages, then F the same way.
#include "common/slope_support.hpp"

#include "fdem/stability/factor_of_safety.hpp"

#include <algorithm>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <sstream>

using namespace fdem;

namespace {

using state = model_state<plane_strain, double>;

/// One slope: a theta and a number of joint sets, its model and the states F is computed from.
struct config {
  double theta = 0;
  int sets = 0;
  slope_geometry g;
  std::vector<double> extra_depths; ///< Table 1's depths, off the 4 m path
  relax_options relax;
  std::unique_ptr<slope_model<plane_strain>> sm;
  struct depth_state {
    double depth;
    bool stable; ///< the stage stood at full strength (else `s` is its unrelaxed start)
    state s;
  };
  std::vector<depth_state> states;
  int blocks = 0;
  double stage_seconds = 0;
};

/// One F: a depth of a config, and (one set, --toe) the same depth on the toe-anchored lattice.
struct point {
  std::size_t cfg, at;
  fos_result r;
  double wall = 0;
  struct anchored {
    bool run = false;          ///< computed (one set, --toe yes)
    bool stable = false;       ///< the stage at this depth stood at full strength
    double failed_depth = NAN; ///< an earlier stage of the path failed here: no F
    fos_result r;
    double wall = 0;
  } toe;
};

/// Excavates `sm` to `depth` (vertical columns) from its current state and relaxes: the
/// stage's equilibrium, or its start (the cut made, not relaxed) when it does not stand.
config::depth_state stage_to(slope_model<plane_strain>& sm, example::stepper& stp,
                             const relax_options& rx, double depth) {
  excavate(sm, excavation_procedure::vertical().at(sm.scene.geometry, depth));
  const state start = sm.model.save();
  sm.model.begin_stage();
  const bool stable = relax(stp, sm.model, rx).verdict == verdict::stable;
  return {depth, stable, stable ? sm.model.save() : start};
}

/// The model of a slope scene with the examples' settings, its relaxation options set (time step
/// of the density scaling, failure distance) and the unexcavated slope relaxed under gravity (by
/// the settings' initial state).
std::unique_ptr<slope_model<plane_strain>> standing_slope(const slope_scene& sc,
                                                          const example::dem_settings& d,
                                                          example::stepper& stp,
                                                          relax_options& rx) {
  rx.energy_window_steps = d.energy_window_steps;
  auto sm = std::make_unique<slope_model<plane_strain>>(example::build(sc, d, rx));
  rx = slope_relax_defaults(sm->scene, rx);
  if (run_start(*sm, stp, rx, d.start).relax.verdict != verdict::stable)
    throw std::runtime_error("the unexcavated slope does not stand");
  return sm;
}

} // namespace

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  std::string thetas_text, step_text, tol_text,
      sets_text = "3,1", parallel_mode = "auto", tensile = "0.6", at_text, per_round_text,
      reduce_tensile = "yes", reduce_intact = "no", toe_text = "yes";
  const auto opt = example::parse_with(
      argc, argv, "fos_depth",
      {{"--theta", "comma-separated joint inclinations [deg] (default 60,65,70,75)", &thetas_text,
        example::number_list(example::number_in(0, 90, true, true, "deg"))},
       {"--sets", "comma-separated numbers of joint sets, 1 or 3 (default 3,1)", &sets_text,
        example::number_list(example::one_of({"1", "3"}))},
       {"--step", "m, depth between stages (default 4; 8 with --quick)", &step_text,
        example::positive("m")},
       {"--tolerance", "width of the final F bracket (default 0.01; 0.05 with --quick)", &tol_text,
        example::positive()},
       {"--tensile", "MPa, tensile strength of the joints (default 0.6, as Table 1)", &tensile,
        example::non_negative("MPa")},
       {"--at", "m, only this depth (a branch off the staged path): the cost of one F", &at_text,
        example::positive("m")},
       {"--per-round",
        "F values tried per round (default 2; 1 = bisection; fos_options::trials_per_round)",
        &per_round_text, example::one_of({"1", "2", "3", "4"})},
       {"--reduce-tensile", "yes|no: divide sigma_t by F too (default yes)", &reduce_tensile,
        example::one_of({"yes", "no"})},
       {"--reduce-intact", "yes|no: reduce the intact rock's strength too (default no)",
        &reduce_intact, example::one_of({"yes", "no"})},
       {"--toe",
        "yes|no: one set also on a lattice shifted to put a set-1 plane through each cut's toe, "
        "column fos_dem_toe (default yes)",
        &toe_text, example::one_of({"yes", "no"})},
       example::parallel_option(&parallel_mode)});
  example::apply_threads(opt);
  const double step =
      step_text.empty() ? (opt.quick ? 8.0 : 4.0) : example::number("--step", step_text);
  detail::require_positive("--step [m]", step);
  const double tolerance =
      tol_text.empty() ? (opt.quick ? 0.05 : 0.01) : example::number("--tolerance", tol_text);
  detail::require_positive("--tolerance", tolerance);
  const double at = at_text.empty() ? NAN : example::number("--at", at_text);
  const int per_round =
      per_round_text.empty() ? 2 : static_cast<int>(example::number("--per-round", per_round_text));
  auto yes_no = [](const std::string& name, const std::string& v) {
    detail::require(v == "yes" || v == "no", name.c_str(), v, "must be yes or no");
    return v == "yes";
  };
  const bool cut_tensile = yes_no("--reduce-tensile", reduce_tensile);
  const bool cut_intact = yes_no("--reduce-intact", reduce_intact);
  const bool toe = yes_no("--toe", toe_text);
  std::vector<double> thetas =
      opt.quick ? std::vector<double>{65} : std::vector<double>{60, 65, 70, 75};
  if (!thetas_text.empty()) thetas = example::numbers("--theta", thetas_text);
  std::vector<int> set_counts;
  for (const double s : example::numbers("--sets", sets_text)) {
    detail::require(s == 1 || s == 3, "--sets entry", s, "must be 1 or 3");
    set_counts.push_back(static_cast<int>(s));
  }
  const auto j = example::joint(0.2, 30, example::number("--tensile", tensile));
  const auto st = example::strength(j);
  const double alpha = deg(45);
  // Table 1's depths (docs/REPRODUCTION.md): the paper's DEM and fdem's (sigma_t 0.6 MPa).
  const std::map<double, std::vector<double>> table1_depths{
      {60, {31, 40}}, {65, {32, 47}}, {70, {36.5, 56}}, {75, {44, 69}}};
  example::dem_settings d;

  std::vector<config> cfgs;
  for (const double th : thetas) {
    const auto eq9 = lem::critical_depth_triangle(alpha, deg(th), st, example::unit_weight);
    if (!eq9.exists) throw std::runtime_error("theta " + std::to_string(th) + ": " + eq9.reason);
    for (const int n : set_counts) {
      config c;
      c.theta = th;
      c.sets = n;
      c.g = slope_geometry::holding_triangle(alpha, deg(th), eq9.depth);
      const auto t1 = table1_depths.find(th);
      if (!std::isnan(at))
        c.extra_depths = {at};
      else if (n == 3 && t1 != table1_depths.end() && j.tensile_strength == 0.6e6)
        c.extra_depths = t1->second;
      cfgs.push_back(std::move(c));
    }
  }

  // Phase 1, per slope: stages every `step` from the unexcavated slope to the first failure,
  // keeping each stage's state (the branches to Table 1's depths start from the 4 m path).
  std::vector<double> cost;
  for (const auto& c : cfgs)
    cost.push_back(c.g.height() * c.g.width);
  example::run_jobs(cfgs.size(), cost, parallel_mode, [&](std::size_t i) {
    auto& c = cfgs[i];
    const example::stopwatch t;
    example::stepper stp;
    c.sm = standing_slope(example::scene(c.g, c.theta, j, c.sets, d), d, stp, c.relax);
    auto& sm = *c.sm;
    c.blocks = sm.model.num_blocks();
    // Excavates to `depth` from the current state and relaxes; records the stage's state.
    auto stage = [&](double depth) {
      c.states.push_back(stage_to(sm, stp, c.relax, depth));
      return c.states.back().stable;
    };
    double prev = 0;
    const double top = excavation_procedure::vertical().max_depth(sm.scene.geometry);
    for (double depth = step; depth <= top + 1e-9; depth += step) {
      for (const double e : c.extra_depths)
        if (e > prev && e < depth) {
          const state here = sm.model.save();
          stage(e);
          sm.model.restore(here);
        }
      if (depth > at) break; // --at: the path need go no deeper
      prev = depth;
      if (!stage(depth)) break;
    }
    c.stage_seconds = t.seconds();
    std::ostringstream line;
    line << "theta " << c.theta << " deg, " << c.sets << " set(s): " << c.states.size()
         << " stages, " << c.blocks << " blocks, " << example::fixed(c.stage_seconds, 1) << " s\n";
    example::say(line.str());
  });

  // Phase 2, every (slope, depth): F by strength reduction of the joint sets from that state,
  // each on its own copy of the slope's model (the copies step on one thread when across).
  std::vector<point> pts;
  cost.clear();
  for (std::size_t i = 0; i < cfgs.size(); ++i)
    for (std::size_t k = 0; k < cfgs[i].states.size(); ++k) {
      if (!std::isnan(at) && cfgs[i].states[k].depth != at) continue;
      pts.push_back({i, k, {}, 0, {}});
      cost.push_back(static_cast<double>(cfgs[i].blocks));
    }
  // Output order (theta, three sets first, depth); the CSV is rewritten after every point, so a
  // killed run keeps the points it finished.
  std::vector<std::size_t> order(pts.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const auto &ca = cfgs[pts[a].cfg], &cb = cfgs[pts[b].cfg];
    if (ca.theta != cb.theta) return ca.theta < cb.theta;
    return ca.sets > cb.sets;
  });
  {
    std::vector<point> sorted;
    std::vector<double> sorted_cost;
    for (const std::size_t q : order) {
      sorted.push_back(pts[q]);
      sorted_cost.push_back(cost[q]);
    }
    pts = std::move(sorted);
    cost = std::move(sorted_cost);
  }
  const std::string dir = opt.out;
  auto lem_at = [&](const point& p) {
    const auto& c = cfgs[p.cfg];
    return lem::factor_of_safety_triangle(alpha, deg(c.theta), c.states[p.at].depth, st,
                                          example::unit_weight);
  };
  // A row's F on the toe-anchored lattice: NaN when not run or when an earlier stage failed.
  auto toe_fos = [](const point& p) { return p.toe.run ? p.toe.r.fos : NAN; };
  std::vector<char> done(pts.size(), 0);
  std::mutex csv_lock; // jobs run on threads of their own (run_jobs): one writer at a time
  auto write_csv = [&]() {
    example::csv out(std::string("theta_deg,sets,depth_m,fos_dem,fos_lem") +
                     (toe ? ",fos_dem_toe" : ""));
    for (std::size_t q = 0; q < pts.size(); ++q) {
      if (!done[q]) continue;
      const auto& p = pts[q];
      const auto& c = cfgs[p.cfg];
      if (toe)
        out.row(c.theta, c.sets, c.states[p.at].depth, p.r.fos, lem_at(p), toe_fos(p));
      else
        out.row(c.theta, c.sets, c.states[p.at].depth, p.r.fos, lem_at(p));
    }
    out.write(dir + "/fos_depth.csv");
  };
  // The search's settings for a slope with its relaxation options.
  auto fos_settings = [&](const config& c, const relax_options& rx) {
    fos_options o;
    o.tolerance = tolerance;
    o.trials_per_round = per_round;
    o.reduce_tensile = cut_tensile;
    o.relax = rx;
    if (!cut_intact) // the joint sets only; intact rock keeps its strength (Eq. 8's wedge)
      for (int k = 0; k < c.sets; ++k)
        o.materials.push_back(k);
    return o;
  };
  const auto mode = example::run_jobs(pts.size(), cost, parallel_mode, [&](std::size_t q) {
    auto& p = pts[q];
    const auto& c = cfgs[p.cfg];
    const example::stopwatch t;
    auto m = c.sm->model;
    p.r = factor_of_safety(m, example::stepper{}, c.states[p.at].s, fos_settings(c, c.relax));
    p.wall = t.seconds();
    std::ostringstream line;
    line << "theta " << c.theta << ", " << c.sets << " set(s), D " << c.states[p.at].depth
         << " m: F " << example::fixed(p.r.fos, 3) << " (" << p.r.trials << " trials, "
         << example::fixed(p.wall, 1) << " s)\n";
    example::say(line.str());
    {
      const std::lock_guard<std::mutex> g(csv_lock);
      done[q] = 1;
      write_csv();
    }
  });

  // Phase 3 (--toe, one set): each depth D on a fresh model whose set-1 lattice is shifted so that
  // one plane passes through the toe of the cut at D (cut::toe(): (D / tan(alpha), z_toe)), the
  // plane of Eq. 8's wedge, excavated along the same stages (every `step`, then D), F the same way.
  std::vector<std::size_t> anchored;
  cost.clear();
  for (std::size_t q = 0; q < pts.size() && toe; ++q)
    if (cfgs[pts[q].cfg].sets == 1) {
      anchored.push_back(q);
      cost.push_back(cfgs[pts[q].cfg].blocks * (cfgs[pts[q].cfg].states[pts[q].at].depth + step));
    }
  example::run_jobs(anchored.size(), cost, parallel_mode, [&](std::size_t i) {
    auto& p = pts[anchored[i]];
    const auto& c = cfgs[p.cfg];
    const double depth = c.states[p.at].depth;
    const example::stopwatch t;
    auto sc = example::scene(c.g, c.theta, j, c.sets, d);
    const Eigen::Vector2d at_toe = excavation_procedure::vertical().at(c.g, depth).toe();
    sc.offsets[0] = sc.joint_sets()[0].offset_through({0.0, at_toe.x(), at_toe.y()});
    example::stepper stp;
    relax_options rx;
    const auto sm = standing_slope(sc, d, stp, rx);
    config::depth_state here{0, true, {}};
    for (double z = step; z < depth - 1e-9 && here.stable; z += step)
      here = stage_to(*sm, stp, rx, z);
    if (!here.stable)
      p.toe.failed_depth = here.depth;
    else {
      here = stage_to(*sm, stp, rx, depth);
      p.toe.stable = here.stable;
      p.toe.r = factor_of_safety(sm->model, example::stepper{}, here.s, fos_settings(c, rx));
    }
    p.toe.wall = t.seconds();
    p.toe.run = true;
    std::ostringstream line;
    line << "theta " << c.theta << ", " << c.sets << " set, toe-anchored, D " << depth << " m: ";
    if (std::isnan(p.toe.failed_depth))
      line << "F " << example::fixed(p.toe.r.fos, 3) << " (" << p.toe.r.trials << " trials, ";
    else
      line << "the " << p.toe.failed_depth << " m stage failed before it (";
    line << example::fixed(p.toe.wall, 1) << " s)\n";
    example::say(line.str());
    {
      const std::lock_guard<std::mutex> g(csv_lock);
      write_csv();
    }
  });

  std::vector<std::string> head{"theta [deg]", "sets",    "D [m]",   "stage at full strength",
                                "DEM F",       "bracket", "Eq. 8 F", "DEM vs Eq. 8",
                                "trials",      "wall [s]"};
  if (toe)
    for (const char* h : {"toe: stage", "toe: DEM F", "toe vs Eq. 8", "toe: wall [s]"})
      head.emplace_back(h);
  example::text_table t{head, {}};
  std::map<double, std::vector<std::string>> per_theta; // gnuplot data rows per theta
  for (const auto& p : pts) {
    const auto& c = cfgs[p.cfg];
    const auto& ds = c.states[p.at];
    const double lem = lem_at(p);
    std::ostringstream row;
    row.precision(10);
    row << c.sets << "," << ds.depth << "," << p.r.fos << "," << lem;
    if (toe) row << "," << toe_fos(p);
    per_theta[c.theta].push_back(row.str());
    std::vector<std::string> cells{example::fixed(c.theta, 0),
                                   std::to_string(c.sets),
                                   example::fixed(ds.depth, 1),
                                   ds.stable ? "stable" : "failed",
                                   example::fixed(p.r.fos, 3),
                                   "[" + example::fixed(p.r.stable_factor, 3) + ", " +
                                       example::fixed(p.r.failed_factor, 3) + "]",
                                   example::fixed(lem, 3),
                                   example::percent(p.r.fos, lem),
                                   std::to_string(p.r.trials),
                                   example::fixed(p.wall, 1)};
    if (toe) {
      const auto& a = p.toe;
      cells.push_back(!a.run ? "-"
                      : !std::isnan(a.failed_depth)
                          ? "failed at " + example::fixed(a.failed_depth, 1)
                      : a.stable ? "stable"
                                 : "failed");
      cells.push_back(example::fixed(toe_fos(p), 3));
      cells.push_back(example::percent(toe_fos(p), lem));
      cells.push_back(a.run ? example::fixed(a.wall, 1) : "-");
    }
    t.add(cells);
  }

  for (const auto& [theta, rows] : per_theta) {
    const std::string base = dir + "/fos_depth_theta" + example::fixed(theta, 0);
    std::string data =
        std::string("sets,depth_m,fos_dem,fos_lem") + (toe ? ",fos_dem_toe" : "") + "\n";
    for (const auto& r : rows)
      data += r + "\n";
    io::write_file_atomic(base + ".dat", data);
    const double th = deg(theta), tp = std::tan(j.friction_angle);
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,600 font ',11'\n"
       << "set output '" << base << ".png'\n"
       << "set datafile separator ','\n"
       << "set title 'F(D), theta " << theta << " deg: DEM strength reduction and LEM Eq. 8 (c "
       << j.cohesion / 1e6 << " MPa, phi 30 deg, sigma\\_t " << j.tensile_strength / 1e6
       << " MPa), alpha 45 deg'\n"
       << "set xlabel 'excavation depth D (m)'\nset ylabel 'factor of safety F'\n"
       << "set key right top\nset grid\nset xrange [0:*]\nset yrange [0:4]\n"
       << "eq8(x) = 2*" << j.cohesion << "/(" << example::unit_weight << "*x*sin(" << th << ")*cos("
       << th << ")) + " << tp << "/tan(" << th << ")\n"
       << "plot [2:*] eq8(x) with lines lw 2 lc rgb 'gray30' title 'LEM, Eq. 8', 1 with lines "
          "dt 2 lc rgb 'black' notitle, '"
       << base
       << ".dat' skip 1 using 2:($1 == 3 ? $3 : 1/0) with linespoints pt 7 ps 1.2 lw 2 lc rgb "
          "'red' title 'DEM, three sets of joints', '' skip 1 using 2:($1 == 1 ? $3 : 1/0) with "
          "linespoints pt 5 ps 1.2 lw 2 lc rgb 'blue' title 'DEM, one set (sets 2, 3 intact)'";
    if (toe)
      gp << ", '' skip 1 using 2:($1 == 1 ? $5 : 1/0) with linespoints pt 9 ps 1.4 lw 2 lc rgb "
            "'dark-green' title 'DEM, one set, a set-1 plane through the toe of each cut'";
    gp << "\n";
    example::gnuplot(base + ".gp", gp.str());
  }

  std::cout << "\nF(D): DEM strength reduction (c / F, tan(phi) / F"
            << (cut_tensile ? ", sigma_t / F" : ", sigma_t kept") << " on the joint sets"
            << (cut_intact ? " and the intact rock" : "; intact rock unreduced")
            << ") from each stage's equilibrium, tolerance " << tolerance
            << ", against Eq. 8. Joint c 0.2 MPa, phi 30 deg, sigma_t " << j.tensile_strength / 1e6
            << " MPa; alpha 45 deg; plane strain, 2 m blocks clipped; "
            << "stages every " << step << " m; 'failed' rows: F of that stage from its start; "
            << (mode == sweep::parallelism::across_points ? "points in parallel"
                                                          : "every thread inside each point")
            << "."
            << (toe ? " toe: one set on a lattice with a set-1 plane through that cut's toe (a "
                      "fresh model per depth, the same stages)."
                    : "")
            << "\n";
  t.print();
  std::cout << "CSV " << dir << "/fos_depth.csv, plots " << dir << "/fos_depth_theta*.png\n"
            << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fos_depth: " << e.what() << "\n";
  return 2;
}
