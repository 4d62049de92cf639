// Fig. 7: critical excavation depth Ds against the natural slope angle alpha (45-70 deg) on the
// Fig. 2 slope (Z_L = 50 tan alpha + 10 m), theta 65 deg, sets 1 and 2 joints (c 0.2 MPa,
// phi 30 deg), set 3 intact; the line Ds = a - b alpha fitted to the DEM against the paper's
// Eq. 10 (Ds = 76 - 1.02 alpha), and the LEM of the same cross-section beside Eq. 9's 54 m.
#include "common/sweep_support.hpp"

#include "fdem/lem/plane_failure.hpp"
#include "fdem/lem/polygon_wedge.hpp"

#include <iostream>

using namespace fdem;

namespace {

constexpr double theta_deg = 65, cohesion_mpa = 0.2, phi_deg = 30, unit_weight = 26.46e3;

/// LEM of the rigid wedge on the set-1 plane through the cut's foot in the same cross-section
/// (Eq. 8 or Eq. 13, whichever case holds); NaN when F > 1 at every admissible depth.
double lem_depth(double alpha_deg) {
  const auto g = slope_geometry::paper_fig2(deg(alpha_deg));
  const auto r = lem::critical_depth_polygon(g.lem_slope(), g.base, deg(theta_deg),
                                             {cohesion_mpa * 1e6, deg(phi_deg)}, unit_weight);
  return r.exists ? r.depth : NAN;
}

} // namespace

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  const auto cli = example::parse_sweep_cli(argc, argv, "fig07");
  const auto alphas = cli.base.quick ? sweep::range(45, 65, 10) : sweep::range(45, 70, 2.5);
  const auto r = example::run_points(
      cli, "fig07", sweep::grid({{"alpha_deg", alphas}}), example::dem_columns(),
      [&](const sweep::point& p, const sweep::point_context&) {
        const auto g = slope_geometry::paper_fig2(deg(p.get("alpha_deg")));
        return example::dem_row(example::sweep_scene(g, theta_deg, cohesion_mpa, phi_deg, 2, cli),
                                cli);
      },
      [](const sweep::point& p) { return std::tan(deg(p.get("alpha_deg"))); }); // ~ blocks

  example::csv out("alpha_deg,ds_dem_m,ds_lem_m");
  std::vector<double> a_all, ds_all, a_fit, ds_fit;
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    const double a = alphas[k], ds = r.value(k, "ds_dem_m");
    out.row(a, ds, lem_depth(a));
    a_all.push_back(a), ds_all.push_back(ds);
    if (ds > 0) a_fit.push_back(a), ds_fit.push_back(ds); // the slope stands unexcavated
  }
  const std::string dir = cli.base.out;
  out.write(dir + "/fig07.csv");
  const auto fit = example::fit_line(a_fit, ds_fit);
  const auto fit_all = example::fit_line(a_all, ds_all);
  const double eq9 =
      lem::critical_depth_triangle(deg(theta_deg), {cohesion_mpa * 1e6, deg(phi_deg)}, unit_weight)
          .depth;

  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,600 font ',11'\n"
     << "set output '" << dir << "/fig07.png'\n"
     << "set datafile separator ','\n"
     << "set title 'Fig. 7: Ds vs natural slope angle (theta 65, c 0.2 MPa, phi 30, sets 1+2 "
        "joints)'\n"
     << "set xlabel 'natural slope angle alpha (deg)'\nset ylabel 'critical depth Ds (m)'\n"
     << "set key left bottom\nset grid\nset xrange [44:71]\nset yrange [0:60]\n"
     << "plot '" << dir
     << "/fig07.csv' skip 1 using 1:2 with linespoints pt 7 lw 2 title 'fdem DEM', "
     << "'' skip 1 using 1:3 with linespoints pt 4 lw 2 title 'fdem LEM, same section', "
     << fit.intercept << " + " << fit.slope
     << "*x dt 2 lw 1 title sprintf('fdem fit %.1f - %.2f alpha (Ds > 0)', " << fit.intercept
     << ", " << -fit.slope << "), "
     << "76 - 1.02*x dt 3 lw 2 lc rgb 'black' title 'paper Eq. 10: 76 - 1.02 alpha', " << eq9
     << " dt 4 lw 2 lc rgb 'gray40' title 'paper LEM, Eq. 9 (54 m)'\n";
  example::gnuplot(dir + "/fig07.gp", gp.str());

  std::cout << "Fig. 7 (alpha sweep, Fig. 2 slope, theta 65 deg, c 0.2 MPa, phi 30 deg, sets 1+2 "
               "joints, plane strain)\n";
  example::text_table fits{{"fit Ds = a - b alpha", "paper (Eq. 10)", "fdem DEM"}, {}};
  fits.add({"a [m], alpha with Ds > 0", "76", example::fixed(fit.intercept)});
  fits.add({"b [m/deg], alpha with Ds > 0", "1.02", example::fixed(-fit.slope, 2)});
  fits.add({"R^2, alpha with Ds > 0", "-", example::fixed(fit.r2, 3)});
  if (fit_all.n != fit.n) {
    fits.add({"a [m], all alpha", "76", example::fixed(fit_all.intercept)});
    fits.add({"b [m/deg], all alpha", "1.02", example::fixed(-fit_all.slope, 2)});
  }
  fits.print();
  std::cout << "\n";
  example::text_table t{{"alpha [deg]", "slope height [m]", "paper DEM (Eq. 10) [m]",
                         "fdem DEM [m]", "DEM vs paper", "fdem LEM, same section [m]",
                         "paper LEM (Eq. 9) [m]"},
                        {}};
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    const double a = alphas[k], ds = r.value(k, "ds_dem_m");
    t.add({example::fixed(a), example::fixed(50 * std::tan(deg(a))), example::fixed(76 - 1.02 * a),
           example::fixed(ds), example::percent(ds, 76 - 1.02 * a), example::fixed(lem_depth(a)),
           example::fixed(eq9)});
  }
  t.print();
  std::cout << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fig07: " << e.what() << "\n";
  return 2;
}
