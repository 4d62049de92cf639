// Fig. 3: displacement of the monitored block (the one containing (x0, y0, z0) = (24.5, 47.5,
// 46.3) m) against the excavation depth, Sect. 4.1's case (alpha 45, theta 65 deg, set 1 joints
// c 0.13 MPa, phi 30 deg, sigma_t 0.6 MPa; sets 2 and 3 intact rock), vertical columns every 1 m,
// continued past the first failed stage to show the displacement running away.
#include "common/slope_support.hpp"

#include <iostream>
#include <sstream>

using namespace fdem;

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  std::string step_text, to_text;
  const auto opt = example::parse_with(
      argc, argv, "fig03",
      {{"--step", "m, stage depth step (default 1; 2 with --quick)", &step_text,
        example::positive("m")},
       {"--to", "m, deepest stage (default 38: 35 m as in Fig. 3, then a little past)", &to_text,
        example::positive("m")}});
  example::apply_threads(opt);
  const double step =
      step_text.empty() ? (opt.quick ? 2.0 : 1.0) : example::number("--step", step_text);
  const double to = to_text.empty() ? 38.0 : example::number("--to", to_text);
  example::dem_settings d;
  const auto s = example::sect41_scene(d);
  relax_options relax;
  auto sm = example::build(s, d, relax);
  const int monitor = find_block(sm.model, example::monitor_point());
  if (monitor < 0) throw std::runtime_error("fig03: no block contains the monitoring point");

  // Displacement since the unexcavated slope came to equilibrium under gravity (the excavation's
  // share; the self-weight settlement before any cut is not the paper's curve).
  Eigen::Vector2d u0 = Eigen::Vector2d::Zero();
  example::csv out("depth_m,displacement_m");
  double first_failed = NAN, last_stable_before = NAN;
  const auto plan = excavation_procedure::vertical().plan(s.geometry, step, to);
  example::run_stages(sm, plan, relax, monitor, [&](const stage_record& r, const auto& m) {
    const Eigen::Vector2d u = m.displacement(monitor);
    if (r.depth == 0) u0 = u;
    const double disp = (u - u0).norm();
    out.row(r.depth, disp);
    const bool stable = r.relax.verdict == verdict::stable;
    if (!stable && std::isnan(first_failed)) first_failed = r.depth;
    if (stable && std::isnan(first_failed)) last_stable_before = r.depth;
    std::cout << "D " << example::fixed(r.depth) << " m: " << to_string(r.relax.verdict) << " ("
              << r.relax.reason << "), monitored block " << example::fixed(disp * 1e3, 3) << " mm, "
              << r.relax.steps << " steps\n";
  });
  const std::string dir = opt.out;
  out.write(dir + "/fig03.csv");

  const auto st = example::strength(s.materials[0]);
  const double eq9 =
      lem::critical_depth_triangle(s.geometry.alpha, s.theta, st, example::unit_weight).depth;
  const auto geo = lem::critical_depth_polygon(s.geometry.lem_slope(), s.geometry.base, s.theta, st,
                                               example::unit_weight);
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,600 font ',11'\n"
     << "set output '" << dir << "/fig03.png'\n"
     << "set datafile separator ','\n"
     << "set title 'Fig. 3: monitored block (y 47.5, z 46.3 m), alpha 45, theta 65, c 0.13 "
        "MPa'\n"
     << "set xlabel 'excavation depth D (m)'\nset ylabel 'displacement (mm)'\n"
     << "set key left top\nset grid\nset logscale y\nset format y '%g'\nset xrange [0:" << to + 1
     << "]\n"
     << "set arrow from " << first_failed << ", graph 0 to " << first_failed
     << ", graph 1 nohead lc rgb 'red' dt 2\n"
     << "set label 'first failed stage' at " << first_failed << ", graph 0.9 right offset -0.5,0\n"
     << "set arrow from " << eq9 << ", graph 0 to " << eq9
     << ", graph 1 nohead lc rgb 'gray40' dt 3\n"
     << "set label 'LEM Eq. 9' at " << eq9 << ", graph 0.8 left offset 0.5,0\n"
     << "plot '" << dir
     << "/fig03.csv' skip 1 using 1:($2*1000) with linespoints pt 7 lw 2 lc rgb 'blue' title "
        "'fdem DEM (since the unexcavated equilibrium)'\n";
  example::gnuplot(dir + "/fig03.gp", gp.str());

  std::cout << "\nFig. 3 (Sect. 4.1: Fig. 2 slope, alpha 45, theta 65 deg, set 1 c 0.13 MPa phi 30 "
               "deg sigma_t 0.6 MPa, sets 2-3 intact; plane strain, 2 m blocks clipped to the "
               "section, vertical columns every "
            << step << " m)\n";
  example::comparison c;
  c.add_text("Ds (last stable before first failed) [m]", "30-35", last_stable_before);
  c.add("first failed stage (runaway) [m]", 35, first_failed);
  c.add_text("LEM Eq. 9 (triangle) [m]", "35.1", eq9);
  c.add_text("LEM, Fig. 2 slope (plateau exit) [m]", "-", geo.depth);
  c.print();
  std::cout << "paper: displacements rise fast past 30 m and run away at 35 m\n"
            << "CSV " << dir << "/fig03.csv, plot " << dir << "/fig03.png\n"
            << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fig03: " << e.what() << "\n";
  return 2;
}
