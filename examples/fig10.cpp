// Fig. 10: the two potential sliding surfaces of the plateau slope at one excavation depth D: a
// joint plane through the cut's foot that daylights in the natural slope face cuts off a
// triangle (case 1), a flatter one that exits on the plateau a quadrilateral (case 2). Each case
// is drawn on its own jointing (the DEM blocks left after the cut), with the plane and the wedge.
#include "common/sweep_support.hpp"

#include "fdem/lem/plane_failure.hpp"
#include "fdem/lem/polygon_wedge.hpp"

#include <iostream>

using namespace fdem;

namespace {

constexpr double depth = 30.0;

std::string polygon_text(const geometry::polygon& p) {
  std::ostringstream os;
  os.precision(10);
  for (std::size_t i = 0; i <= p.size(); ++i)
    os << p[i % p.size()].x() << " " << p[i % p.size()].y() << "\n";
  return os.str() + "\n";
}

} // namespace

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  const auto cli = example::parse_sweep_cli(argc, argv, "fig10");
  const auto g = example::plateau_geometry();
  const auto slope = g.lem_slope();
  const std::string dir = cli.base.out;
  const double thetas[2] = {70, 55}; // case 1, case 2 at D = 30 m

  example::csv out("case,theta_deg,depth_m,area_m2");
  example::text_table t{{"case", "theta [deg]", "D [m]", "exit (y, z) [m]", "wedge area [m^2]",
                         "closed form [m^2]", "LEM F at D"},
                        {}};
  const lem::joint_strength strength{0.2e6, deg(30)};
  for (int i = 0; i < 2; ++i) {
    const double th = thetas[i];
    const auto mode = lem::sliding_case(slope, deg(th), depth);
    detail::require(static_cast<int>(mode) == i + 1, "fig10 theta", th,
                    "does not give the case it is meant to show");
    const lem::sliding_plane plane{{depth / std::tan(g.alpha), g.base}, deg(th)};
    const auto w = lem::wedge_above_plane(lem::excavated_section(slope, g.base, depth), plane);
    // Eq. 6 for the triangle; half the bracket of Eq. 13 for the quadrilateral.
    const double ta = std::tan(g.alpha), tt = std::tan(deg(th)), Z = slope.height;
    const double closed =
        i == 0 ? lem::triangular_wedge_area(g.alpha, deg(th), depth)
               : 0.5 * (-depth * depth / ta + depth * (slope.width - slope.plateau + Z / ta) +
                        Z * (Z / tt + slope.plateau - slope.width));
    out.row(i + 1, th, depth, w.area);
    t.add({std::to_string(i + 1), example::fixed(th), example::fixed(depth),
           "(" + example::fixed(w.exit.x()) + ", " + example::fixed(w.exit.y()) + ")",
           example::fixed(w.area), example::fixed(closed),
           example::fixed(lem::factor_of_safety_plateau(slope, deg(th), depth, strength, 26.46e3),
                          3)});

    // The blocks left after the cut, on this case's jointing, sets as in Sect. 3.1.
    auto sm = make_slope_model<plane_strain>(example::sweep_scene(g, th, 0.2, 30, 2, cli));
    excavate(sm, excavation_procedure::vertical().at(g, depth));
    std::string blocks;
    for (int b = 0; b < sm.model.num_blocks(); ++b)
      if (sm.model.is_active(b)) blocks += polygon_text(sm.model.shape(b).outline);
    const std::string tag = std::to_string(i + 1);
    io::write_file_atomic(dir + "/fig10_blocks_case" + tag + ".dat", blocks);
    io::write_file_atomic(dir + "/fig10_wedge_case" + tag + ".dat", polygon_text(w.region));
    std::ostringstream pl;
    pl << plane.point.x() << " " << plane.point.y() << "\n"
       << w.exit.x() << " " << w.exit.y() << "\n";
    io::write_file_atomic(dir + "/fig10_plane_case" + tag + ".dat", pl.str());
  }
  out.write(dir + "/fig10.csv");

  std::ostringstream gp;
  gp << "set terminal pngcairo size 1400,560 font ',11'\n"
     << "set output '" << dir << "/fig10.png'\n"
     << "set multiplot layout 1,2 title 'Fig. 10: two potential sliding surfaces at D = " << depth
     << " m (plateau slope alpha 45, Z_L 60 m, d 30 m)'\n"
     << "set size ratio -1\nset xrange [-2:92]\nset yrange [-2:74]\nset key left top\n"
     << "set xlabel 'y (m)'\nset ylabel 'z (m)'\n";
  for (int i = 0; i < 2; ++i) {
    const std::string tag = std::to_string(i + 1);
    gp << "set title 'case " << tag << ": theta " << thetas[i] << " deg, "
       << (i == 0 ? "triangle (exits on the face)" : "quadrilateral (exits on the plateau)")
       << "'\n"
       << "plot '" << dir << "/fig10_wedge_case" << tag
       << ".dat' with filledcurves closed fc rgb '#f4a582' title 'sliding wedge', '" << dir
       << "/fig10_blocks_case" << tag << ".dat' with lines lc rgb 'gray50' lw 0.5 title 'blocks', '"
       << dir << "/fig10_plane_case" << tag
       << ".dat' with lines lc rgb 'red' lw 3 title 'sliding plane'\n";
  }
  gp << "unset multiplot\n";
  example::gnuplot(dir + "/fig10.gp", gp.str());

  std::cout << "Fig. 10 (plateau slope alpha 45 deg, Z_L " << g.height() << " m, d " << g.plateau()
            << " m, cut D " << depth << " m; the paper draws the two cases without numbers)\n";
  t.print();
  std::cout << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fig10: " << e.what() << "\n";
  return 2;
}
