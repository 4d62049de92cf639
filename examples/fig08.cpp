// Fig. 8: critical excavation depth Ds against the joint cohesion c for two joint inclinations
// (theta 60 and 70 deg) on the Fig. 2 slope (alpha 45 deg), sets 1 and 2 joints (phi 30 deg),
// set 3 intact; a least-squares line per theta with its R^2 (the paper: "Ds is linear with c"),
// its slope beside Eq. 9's dDs/dc and the LEM of the same cross-section.
#include "common/sweep_support.hpp"

#include "fdem/lem/plane_failure.hpp"
#include "fdem/lem/polygon_wedge.hpp"

#include <iostream>

using namespace fdem;

namespace {

constexpr double alpha_deg = 45, phi_deg = 30, unit_weight = 26.46e3;
const std::vector<double> thetas{60, 70};

double lem_depth(double theta_deg, double c_mpa) {
  const auto g = slope_geometry::paper_fig2(deg(alpha_deg));
  const auto r = lem::critical_depth_polygon(g.lem_slope(), g.base, deg(theta_deg),
                                             {c_mpa * 1e6, deg(phi_deg)}, unit_weight);
  return r.exists ? r.depth : NAN;
}

/// Eq. 9 is linear in c: dDs/dc [m/MPa].
double eq9_slope(double theta_deg) {
  return lem::critical_depth_triangle(deg(theta_deg), {1e6, deg(phi_deg)}, unit_weight).depth;
}

} // namespace

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  const auto cli = example::parse_sweep_cli(argc, argv, "fig08");
  const auto cs = cli.base.quick ? sweep::range(0.06, 0.16, 0.05) : sweep::range(0.06, 0.16, 0.02);
  const auto pts = sweep::grid({{"theta_deg", thetas}, {"cohesion_mpa", cs}});
  const auto r = example::run_points(
      cli, "fig08", pts, example::dem_columns(),
      [&](const sweep::point& p, const sweep::point_context&) {
        const auto g = slope_geometry::paper_fig2(deg(alpha_deg));
        return example::dem_row(
            example::sweep_scene(g, p.get("theta_deg"), p.get("cohesion_mpa"), phi_deg, 2, cli),
            cli);
      },
      [](const sweep::point& p) { return p.get("cohesion_mpa"); }); // deeper cuts, more stages

  example::csv out("theta_deg,cohesion_mpa,ds_dem_m");
  example::csv fits("theta_deg,slope_m_per_mpa,intercept_m,r2,eq9_slope_m_per_mpa");
  std::vector<example::line_fit> fit;
  for (double th : thetas) {
    std::vector<double> x, y;
    for (std::size_t k = 0; k < pts.size(); ++k)
      if (pts[k].get("theta_deg") == th) {
        out.row(th, pts[k].get("cohesion_mpa"), r.value(k, "ds_dem_m"));
        x.push_back(pts[k].get("cohesion_mpa"));
        y.push_back(r.value(k, "ds_dem_m"));
      }
    fit.push_back(example::fit_line(x, y));
    fits.row(th, fit.back().slope, fit.back().intercept, fit.back().r2, eq9_slope(th));
  }
  const std::string dir = cli.base.out;
  out.write(dir + "/fig08.csv");
  fits.write(dir + "/fig08_fit.csv");

  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,600 font ',11'\n"
     << "set output '" << dir << "/fig08.png'\n"
     << "set datafile separator ','\n"
     << "set title 'Fig. 8: Ds vs joint cohesion (alpha 45, phi 30, sets 1+2 joints)'\n"
     << "set xlabel 'joint cohesion c (MPa)'\nset ylabel 'critical depth Ds (m)'\n"
     << "set key left top\nset grid\nset xrange [0.055:0.165]\nset yrange [0:55]\n"
     << "f = '" << dir << "/fig08.csv'\nplot ";
  for (std::size_t i = 0; i < thetas.size(); ++i)
    gp << (i ? ", " : "") << "f skip 1 using 2:($1==" << thetas[i] << " ? $3 : NaN) with points pt "
       << 7 + 2 * i << " ps 1.5 lc " << i + 1 << " title 'fdem DEM, theta " << thetas[i] << "', "
       << fit[i].intercept << " + " << fit[i].slope << "*x lc " << i + 1
       << " title sprintf('fit, R^2 = %.4f', " << fit[i].r2 << "), " << eq9_slope(thetas[i])
       << "*x dt 3 lc " << i + 1 << " title 'Eq. 9, theta " << thetas[i] << "'";
  gp << "\n";
  example::gnuplot(dir + "/fig08.gp", gp.str());

  std::cout << "Fig. 8 (cohesion sweep, Fig. 2 slope, alpha 45 deg, phi 30 deg, sets 1+2 joints, "
               "plane strain)\n";
  example::text_table ft{{"theta [deg]", "paper", "fdem DEM R^2", "fdem DEM dDs/dc [m/MPa]",
                          "fdem DEM intercept [m]", "LEM same section R^2",
                          "LEM same section dDs/dc", "Eq. 9 dDs/dc [m/MPa]"},
                         {}};
  for (std::size_t i = 0; i < thetas.size(); ++i) {
    std::vector<double> x, y;
    for (double c : cs)
      x.push_back(c), y.push_back(lem_depth(thetas[i], c));
    const auto lf = example::fit_line(x, y);
    ft.add({example::fixed(thetas[i]), "linear, rising", example::fixed(fit[i].r2, 4),
            example::fixed(fit[i].slope), example::fixed(fit[i].intercept),
            example::fixed(lf.r2, 4), example::fixed(lf.slope),
            example::fixed(eq9_slope(thetas[i]))});
  }
  ft.print();
  std::cout << "\n";
  example::text_table t{{"theta [deg]", "c [MPa]", "fdem DEM [m]", "fdem LEM, same section [m]",
                         "Eq. 9 [m]", "DEM vs LEM"},
                        {}};
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const double th = pts[k].get("theta_deg"), c = pts[k].get("cohesion_mpa");
    const double ds = r.value(k, "ds_dem_m"), lem = lem_depth(th, c);
    t.add({example::fixed(th), example::fixed(c, 2), example::fixed(ds), example::fixed(lem),
           example::fixed(c * eq9_slope(th)), example::percent(ds, lem)});
  }
  t.print();
  std::cout << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fig08: " << e.what() << "\n";
  return 2;
}
