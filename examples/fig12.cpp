// Fig. 12: DEM critical excavation depth against the joint inclination theta with all three
// sets of joints (c 0.2 MPa, phi 30 deg) on the plateau slope of Figs. 10-11, beside the LEM of
// the same slope (Fig. 11), and the paper's Table 1 at theta 60-75 deg (Ds by both methods and
// the LEM factor of safety at the DEM's depth).
#include "common/sweep_support.hpp"

#include "fdem/lem/plane_failure.hpp"
#include "fdem/lem/polygon_wedge.hpp"

#include <iostream>

using namespace fdem;

namespace {

constexpr double cohesion_mpa = 0.2, phi_deg = 30, unit_weight = 26.46e3;
const lem::joint_strength strength{cohesion_mpa * 1e6, deg(phi_deg)};

double lem_depth(const slope_geometry& g, double theta_deg) {
  const auto r =
      lem::critical_depth_polygon(g.lem_slope(), g.base, deg(theta_deg), strength, unit_weight);
  return r.exists ? r.depth : NAN;
}

/// The LEM factor of safety of the wedge on the plane through the cut's foot at depth D; NaN
/// when there is no cut or the plane runs into the fixed back boundary.
double lem_fos(const slope_geometry& g, double theta_deg, double depth) {
  const auto s = g.lem_slope();
  if (!(depth > 0) || lem::sliding_case(s, deg(theta_deg), depth) == lem::wedge_case::none)
    return NAN;
  return lem::factor_of_safety_plateau(s, deg(theta_deg), depth, strength, unit_weight);
}

} // namespace

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  const auto cli = example::parse_sweep_cli(argc, argv, "fig12");
  const auto g = example::plateau_geometry();
  const auto thetas = cli.base.quick ? std::vector<double>{55, 65, 75} : sweep::range(50, 75, 2.5);
  const auto r = example::run_points(
      cli, "fig12", sweep::grid({{"theta_deg", thetas}}), example::dem_columns(),
      [&](const sweep::point& p, const sweep::point_context&) {
        return example::dem_row(
            example::sweep_scene(g, p.get("theta_deg"), cohesion_mpa, phi_deg, 3, cli), cli);
      },
      [](const sweep::point& p) { return p.get("theta_deg"); }); // deeper cuts at steeper theta

  example::csv out("theta_deg,ds_dem_m,ds_lem_m");
  for (std::size_t k = 0; k < thetas.size(); ++k)
    out.row(thetas[k], r.value(k, "ds_dem_m"), lem_depth(g, thetas[k]));
  const std::string dir = cli.base.out;
  out.write(dir + "/fig12.csv");

  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,600 font ',11'\n"
     << "set output '" << dir << "/fig12.png'\n"
     << "set datafile separator ','\n"
     << "set title 'Fig. 12: DEM Ds vs joint inclination, three sets of joints (plateau slope "
        "alpha 45, Z_L 60 m, d 30 m)'\n"
     << "set xlabel 'joint inclination theta (deg)'\nset ylabel 'critical depth Ds (m)'\n"
     << "set key left top\nset grid\nset xrange [48:77]\nset yrange [20:80]\n"
     << "plot '" << dir
     << "/fig12.csv' skip 1 using 1:2 with linespoints pt 7 lw 2 title 'fdem DEM', "
     << "'' skip 1 using 1:3 with linespoints pt 4 lw 2 title 'fdem LEM, same slope', "
     << g.height() << " lc rgb 'gray60' title 'slope height', "
     << "'-' using 1:2 with linespoints pt 5 ps 1.5 lc rgb 'black' dt 2 title 'paper DEM (Table "
        "1)', "
     << "'-' using 1:2 with linespoints pt 9 ps 1.5 lc rgb 'gray40' dt 3 title 'paper LEM (Table "
        "1)'\n"
     << "60,31\n65,32\n70,36.5\n75,44\ne\n60,52.4\n65,54\n70,59\n75,71.5\ne\n";
  example::gnuplot(dir + "/fig12.gp", gp.str());

  std::cout << "Fig. 12 (DEM, three sets of joints, plateau slope alpha 45 deg, Z_L " << g.height()
            << " m, d " << g.plateau() << " m; c 0.2 MPa, phi 30 deg; plane strain)\n";
  example::text_table t{{"theta [deg]", "fdem DEM [m]", "fdem LEM, same slope [m]", "DEM vs LEM",
                         "fdem LEM F at DEM depth"},
                        {}};
  for (std::size_t k = 0; k < thetas.size(); ++k) {
    const double ds = r.value(k, "ds_dem_m"), lem = lem_depth(g, thetas[k]);
    t.add({example::fixed(thetas[k]), example::fixed(ds), example::fixed(lem),
           example::percent(ds, lem), example::fixed(lem_fos(g, thetas[k], ds), 2)});
  }
  t.print();
  std::cout << "\nTable 1 (paper) beside fdem:\n";
  example::text_table t1{{"theta [deg]", "paper DEM [m]", "fdem DEM [m]", "paper LEM [m]",
                          "fdem LEM [m]", "paper F (LEM at DEM depth)",
                          "fdem F (LEM at DEM depth)"},
                         {}};
  const double paper_dem[4] = {31, 32, 36.5, 44}, paper_lem[4] = {52.4, 54, 59, 71.5},
               paper_f[4] = {1.46, 1.50, 1.49, 1.53};
  for (int i = 0; i < 4; ++i) {
    const double th = 60 + 5 * i;
    double ds = NAN;
    for (std::size_t k = 0; k < thetas.size(); ++k)
      if (thetas[k] == th) ds = r.value(k, "ds_dem_m");
    t1.add({example::fixed(th, 0), example::fixed(paper_dem[i]), example::fixed(ds),
            example::fixed(paper_lem[i]), example::fixed(lem_depth(g, th)),
            example::fixed(paper_f[i], 2), example::fixed(lem_fos(g, th, ds), 2)});
  }
  t1.print();
  std::cout << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fig12: " << e.what() << "\n";
  return 2;
}
