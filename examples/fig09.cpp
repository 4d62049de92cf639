// Fig. 9: critical excavation depth Ds against the joint friction angle phi for c = 0.12 and
// 0.2 MPa on the Fig. 2 slope (alpha 45, theta 65 deg), sets 1 and 2 joints (as in Figs. 7-8),
// set 3 intact; the paper: at c 0.12 MPa, Ds falls from 20 m to 15 m as phi falls from 32.5 to 0.
#include "common/sweep_support.hpp"

#include "fdem/lem/plane_failure.hpp"
#include "fdem/lem/polygon_wedge.hpp"

#include <iostream>

using namespace fdem;

namespace {

constexpr double alpha_deg = 45, theta_deg = 65, unit_weight = 26.46e3;
const std::vector<double> cohesions{0.12, 0.2};

double lem_depth(double c_mpa, double phi_deg) {
  const auto g = slope_geometry::paper_fig2(deg(alpha_deg));
  const auto r = lem::critical_depth_polygon(g.lem_slope(), g.base, deg(theta_deg),
                                             {c_mpa * 1e6, deg(phi_deg)}, unit_weight);
  return r.exists ? r.depth : NAN;
}

double eq9(double c_mpa, double phi_deg) {
  const auto r =
      lem::critical_depth_triangle(deg(theta_deg), {c_mpa * 1e6, deg(phi_deg)}, unit_weight);
  return r.exists ? r.depth : NAN;
}

} // namespace

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  const auto cli = example::parse_sweep_cli(argc, argv, "fig09");
  const std::vector<double> phis =
      cli.base.quick ? std::vector<double>{0, 15, 32.5}
                     : std::vector<double>{0, 5, 10, 15, 20, 25, 30, 32.5, 35, 40};
  const auto pts = sweep::grid({{"cohesion_mpa", cohesions}, {"phi_deg", phis}});
  const auto r = example::run_points(
      cli, "fig09", pts, example::dem_columns(),
      [&](const sweep::point& p, const sweep::point_context&) {
        const auto g = slope_geometry::paper_fig2(deg(alpha_deg));
        return example::dem_row(
            example::sweep_scene(g, theta_deg, p.get("cohesion_mpa"), p.get("phi_deg"), 2, cli),
            cli);
      },
      [](const sweep::point& p) { return eq9(p.get("cohesion_mpa"), p.get("phi_deg")); });

  example::csv out("cohesion_mpa,phi_deg,ds_dem_m");
  for (std::size_t k = 0; k < pts.size(); ++k)
    out.row(pts[k].get("cohesion_mpa"), pts[k].get("phi_deg"), r.value(k, "ds_dem_m"));
  const std::string dir = cli.base.out;
  out.write(dir + "/fig09.csv");

  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,600 font ',11'\n"
     << "set output '" << dir << "/fig09.png'\n"
     << "set datafile separator ','\n"
     << "set title 'Fig. 9: Ds vs joint friction angle (alpha 45, theta 65, sets 1+2 joints)'\n"
     << "set xlabel 'joint friction angle phi (deg)'\nset ylabel 'critical depth Ds (m)'\n"
     << "set key left top\nset grid\nset xrange [-1:41]\nset yrange [0:60]\n"
     << "f = '" << dir << "/fig09.csv'\n"
     << "eq9(c, p) = p < 65 ? 2*c*1e6/(26460*cos(65*pi/180)**2*(tan(65*pi/180)-tan(p*pi/180))) : "
        "NaN\n"
     << "plot ";
  for (std::size_t i = 0; i < cohesions.size(); ++i)
    gp << (i ? ", " : "") << "f skip 1 using 2:($1==" << cohesions[i]
       << " ? $3 : NaN) with linespoints pt " << 7 + 2 * i << " lw 2 lc " << i + 1
       << " title 'fdem DEM, c " << cohesions[i] << " MPa', eq9(" << cohesions[i] << ", x) dt 3 lc "
       << i + 1 << " title 'Eq. 9, c " << cohesions[i] << " MPa'";
  gp << ", '-' using 1:2 with points pt 5 ps 1.8 lc rgb 'black' title 'paper, c 0.12 MPa'\n"
     << "0,15\n32.5,20\ne\n";
  example::gnuplot(dir + "/fig09.gp", gp.str());

  std::cout << "Fig. 9 (friction sweep, Fig. 2 slope, alpha 45 deg, theta 65 deg, sets 1+2 joints, "
               "plane strain)\n";
  example::text_table t{{"c [MPa]", "phi [deg]", "paper DEM [m]", "fdem DEM [m]",
                         "fdem LEM, same section [m]", "Eq. 9 [m]"},
                        {}};
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const double c = pts[k].get("cohesion_mpa"), phi = pts[k].get("phi_deg");
    std::string paper = "-";
    if (c == 0.12 && phi == 0) paper = "15";
    if (c == 0.12 && phi == 32.5) paper = "20";
    t.add({example::fixed(c, 2), example::fixed(phi), paper, example::fixed(r.value(k, "ds_dem_m")),
           example::fixed(lem_depth(c, phi)), example::fixed(eq9(c, phi))});
  }
  t.print();
  for (double c : cohesions) {
    double d0 = NAN, d32 = NAN;
    for (std::size_t k = 0; k < pts.size(); ++k)
      if (pts[k].get("cohesion_mpa") == c) {
        if (pts[k].get("phi_deg") == 0) d0 = r.value(k, "ds_dem_m");
        if (pts[k].get("phi_deg") == 32.5) d32 = r.value(k, "ds_dem_m");
      }
    std::cout << "c " << c << " MPa: Ds(phi 0) / Ds(phi 32.5) = " << example::fixed(d0 / d32, 2)
              << (c == 0.12 ? " (paper 15/20 = 0.75" : " (paper: -")
              << ", Eq. 9: " << example::fixed(eq9(c, 0) / eq9(c, 32.5), 2) << ")\n";
  }
  std::cout << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fig09: " << e.what() << "\n";
  return 2;
}
