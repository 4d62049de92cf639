// Fig. 11: LEM critical excavation depth against the joint inclination theta on the plateau slope
// of Fig. 10 (alpha 45 deg, c 0.2 MPa, phi 30 deg): case 1 (triangle, Eq. 11), case 2
// (quadrilateral exiting on the plateau, F = 1 in Eq. 13) and the one that governs; the paper
// finds the minimum at 55-65 deg, Eq. 12 puts case 1's at 45 + phi/2 = 60 deg.
#include "common/sweep_support.hpp"

#include "fdem/lem/plane_failure.hpp"

#include <iostream>

using namespace fdem;

namespace {

constexpr double cohesion_mpa = 0.2, phi_deg = 30, unit_weight = 26.46e3;
const lem::joint_strength strength{cohesion_mpa * 1e6, deg(phi_deg)};

/// F = 1 of Eq. 13 over the depths whose plane exits on the plateau (case 2); NaN when F stays
/// above 1 there, or when F <= 1 already where case 2 begins (case 1 fails first).
double case2_depth(const lem::plateau_slope& s, double theta) {
  const double ta = std::tan(s.alpha), z_t = s.height / std::tan(theta);
  double lo = std::max(ta * (s.width - s.plateau - z_t), 1e-9);
  double hi = std::min(s.height, ta * (s.width - z_t)) * (1 - 1e-12);
  if (hi <= lo) return NAN;
  auto fos = [&](double d) {
    return lem::factor_of_safety_quadrilateral(s, theta, d, strength, unit_weight);
  };
  if (fos(hi) > 1 || (lo > 1e-9 && fos(lo) <= 1)) return NAN;
  for (int i = 0; i < 200 && hi - lo > 1e-9; ++i)
    (fos(0.5 * (lo + hi)) > 1 ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

} // namespace

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  const auto cli = example::parse_sweep_cli(argc, argv, "fig11");
  const auto g = example::plateau_geometry();
  const auto slope = g.lem_slope();
  const auto thetas = sweep::range(46, 86, cli.base.quick ? 4 : 1);

  example::csv out("theta_deg,ds_case1_m,ds_case2_m,ds_lem_m,case");
  double best = INFINITY, best_theta = NAN;
  std::vector<double> governing;
  for (double th : thetas) {
    const auto c1 = lem::critical_depth_triangle(deg(th), strength, unit_weight);
    const double ds1 = c1.exists ? c1.depth : NAN;
    const double ds2 = case2_depth(slope, deg(th));
    const auto gov = lem::critical_depth_plateau(slope, deg(th), strength, unit_weight);
    const double ds = gov.exists ? gov.depth : NAN;
    out.row(th, ds1, ds2, ds, gov.exists ? static_cast<int>(gov.mode) : 0);
    governing.push_back(ds);
    if (gov.exists && ds < best) best = ds, best_theta = th;
  }
  const std::string dir = cli.base.out;
  out.write(dir + "/fig11.csv");

  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,600 font ',11'\n"
     << "set output '" << dir << "/fig11.png'\n"
     << "set datafile separator ','\n"
     << "set title 'Fig. 11: LEM Ds vs joint inclination (plateau slope: alpha 45, Z_L 60 m, d 30 "
        "m; c 0.2 MPa, phi 30)'\n"
     << "set xlabel 'joint inclination theta (deg)'\nset ylabel 'critical depth Ds (m)'\n"
     << "set key right top\nset grid\nset xrange [45:87]\nset yrange [30:100]\n"
     << "set arrow from 60,30 to 60,100 nohead dt 3 lc rgb 'gray40'\n"
     << "set label 'Eq. 12: 45 + phi/2' at 60.5,95\n"
     << "set object 1 rect from 55,30 to 65,100 fc rgb '#eeeeee' fs solid 0.5 noborder behind\n"
     << "set label 'paper minimum: 55-65' at 55.5,33\n"
     << "plot '" << dir
     << "/fig11.csv' skip 1 using 1:2 with lines lw 2 dt 2 title 'case 1 (Eq. 11)', "
     << "'' skip 1 using 1:3 with lines lw 2 dt 4 title 'case 2 (Eq. 13, F = 1)', "
     << "'' skip 1 using 1:4 with points pt 7 ps 0.8 lc rgb 'black' title 'governing (LEM Ds)', "
     << g.height() << " lc rgb 'gray60' title 'slope height Z_L'\n";
  example::gnuplot(dir + "/fig11.gp", gp.str());

  std::cout << "Fig. 11 (LEM, plateau slope alpha 45 deg, Z_L " << g.height() << " m, d "
            << g.plateau() << " m; c 0.2 MPa, phi 30 deg)\n";
  example::text_table t{{"quantity", "paper", "fdem"}, {}};
  t.add({"theta of the minimum LEM Ds [deg]", "55-65", example::fixed(best_theta)});
  t.add({"minimum LEM Ds [m]", "-", example::fixed(best)});
  t.add({"Eq. 12 most dangerous theta (case 1) [deg]", "60",
         example::fixed(lem::most_dangerous_theta(deg(phi_deg)) * 180 / M_PI)});
  for (double th : {60.0, 65.0, 70.0, 75.0}) {
    const auto c1 = lem::critical_depth_triangle(deg(th), strength, unit_weight);
    const auto gov = lem::critical_depth_plateau(slope, deg(th), strength, unit_weight);
    const std::string paper = th == 60 ? "52.4" : th == 65 ? "54" : th == 70 ? "59" : "71.5";
    t.add({"Table 1 LEM Ds, theta " + example::fixed(th, 0) + " [m]: Eq. 11 / this slope", paper,
           example::fixed(c1.depth) + " / " +
               (gov.exists ? example::fixed(gov.depth) + " (case " +
                                 std::to_string(static_cast<int>(gov.mode)) + ")"
                           : "none (F > 1 up to the crest)")});
  }
  t.print();
  std::cout << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fig11: " << e.what() << "\n";
  return 2;
}
