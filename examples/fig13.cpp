// Fig. 13: critical excavation depth against the joint inclination theta with one set of joints
// (set 1; sets 2 and 3 intact rock), DEM against the LEM of Eq. 9. Each theta gets a slope tall
// enough that the plane through the cut's foot exits on the natural face (a triangular wedge, as
// Eq. 9 assumes), checked with the clipped-polygon LEM of the same slope.
#include "common/slope_support.hpp"

#include <iostream>
#include <sstream>

using namespace fdem;

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  std::string cohesion = "0.13", resolution, step, thetas_text, spacing, shift, intact_tensile,
              parallel_mode = "auto", damping = "local";
  const auto opt = example::parse_with(
      argc, argv, "fig13",
      {{"--cohesion", "MPa, cohesion of the set-1 joints (default 0.13, Sect. 4.1)", &cohesion,
        example::non_negative("MPa")},
       {"--resolution", "m, final depth bracket (default 0.5; 1 with --quick)", &resolution,
        example::positive("m")},
       {"--step", "m, coarse stage step before marching at the resolution (default 4)", &step,
        example::positive("m")},
       {"--spacing", "m, joint spacing of every set (default 2)", &spacing, example::positive("m")},
       {"--shift",
        "fraction of the spacing the set-1 planes are moved by (default 0: a plane "
        "through the toe)",
        &shift, example::number_in(-1, 1, false, false)},
       {"--intact-tensile", "MPa, tensile strength of the intact rock (default 0.6, Sect. 4.1)",
        &intact_tensile, example::non_negative("MPa")},
       {"--theta", "comma-separated joint inclinations [deg] (default 50,55,...,80)", &thetas_text,
        example::number_list(example::number_in(0, 90, true, true, "deg"))},
       example::parallel_option(&parallel_mode),
       example::damping_option(&damping)});
  example::apply_threads(opt);
  example::dem_settings d;
  d.adaptive_damping = damping == "adaptive";
  d.resolution =
      resolution.empty() ? (opt.quick ? 1.0 : 0.5) : example::number("--resolution", resolution);
  if (!step.empty()) d.step = example::number("--step", step);
  if (!spacing.empty()) d.spacing = example::number("--spacing", spacing);
  if (!shift.empty()) d.set1_shift = example::number("--shift", shift);
  const auto j = example::joint(example::number("--cohesion", cohesion));
  std::vector<double> thetas =
      opt.quick ? std::vector<double>{60, 70, 80} : std::vector<double>{50, 55, 60, 65, 70, 75, 80};
  if (!thetas_text.empty()) thetas = example::numbers("--theta", thetas_text);
  const double alpha = deg(45);
  const auto st = example::strength(j);

  example::csv out("theta_deg,ds_dem_m,ds_lem_eq9_m,ds_lem_geometry_m");
  example::text_table t{{"theta [deg]", "slope H x Y_L [m]", "blocks", "fdem DEM Ds [m]",
                         "bracket [m]", "LEM Eq. 9 [m]", "LEM same slope [m]", "DEM vs Eq. 9",
                         "moved: blocks, set 1 / intact boundary [m], F", "wall [s]"},
                        {}};
  // Each theta's slope and LEM first (cheap, serial), then the critical depths, in parallel
  // across thetas or one after the other (--parallel, example::run_jobs).
  struct theta_point {
    double theta;
    lem::critical_depth eq9;
    slope_geometry g;
    double geo_depth;
    example::dem_depth r;
    double wall = 0;
  };
  std::vector<theta_point> pts;
  for (const double th : thetas) {
    const auto eq9 = lem::critical_depth_triangle(alpha, deg(th), st, example::unit_weight);
    if (!eq9.exists) {
      std::cout << "theta " << th << ": " << eq9.reason << "\n";
      continue;
    }
    const auto g = slope_geometry::holding_triangle(alpha, deg(th), eq9.depth);
    const auto geo =
        lem::critical_depth_polygon(g.lem_slope(), g.base, deg(th), st, example::unit_weight);
    if (!geo.exists || geo.mode != lem::wedge_case::triangle)
      throw std::runtime_error("fig13: the slope for theta " + std::to_string(th) +
                               " does not hold a triangular wedge: " + geo.reason);
    pts.push_back({th, eq9, g, geo.depth, {}, 0.0});
  }
  std::vector<double> cost;
  for (const auto& p : pts)
    cost.push_back(p.g.height() * p.g.width);
  const auto mode = example::run_jobs(pts.size(), cost, parallel_mode, [&](std::size_t i) {
    auto& p = pts[i];
    const example::stopwatch point;
    try {
      auto sc = example::scene(p.g, p.theta, j, 1, d);
      if (!intact_tensile.empty())
        for (std::size_t k = 1; k < 3; ++k)
          sc.materials[k].tensile_strength =
              1e6 * example::number("--intact-tensile", intact_tensile);
      p.r = example::critical_depth(sc, d);
    } catch (const std::exception& e) {
      throw std::runtime_error("theta " + std::to_string(p.theta) + ": " + e.what());
    }
    p.wall = point.seconds();
    std::ostringstream line;
    line << "theta " << p.theta << " deg done: Ds " << example::fixed(p.r.ds()) << " m ("
         << p.r.result.reason << "), " << p.wall << " s\n";
    example::say(line.str());
  });
  for (const auto& p : pts) {
    const auto& r = p.r;
    const auto& g = p.g;
    out.row(p.theta, r.ds(), p.eq9.depth, p.geo_depth);
    t.add(
        {example::fixed(p.theta, 0),
         example::fixed(g.height(), 0) + " x " + example::fixed(g.width, 0),
         std::to_string(r.blocks), example::fixed(r.ds()),
         "[" + example::fixed(r.result.depth) + ", " + example::fixed(r.result.failed_depth) + "]",
         example::fixed(p.eq9.depth), example::fixed(p.geo_depth),
         example::percent(r.ds(), p.eq9.depth), example::moved_text(r.moved),
         example::fixed(p.wall, 1)});
  }
  const std::string dir = opt.out;
  out.write(dir + "/fig13.csv");

  std::ostringstream gp;
  const double c = j.cohesion, tp = std::tan(j.friction_angle);
  gp << "set terminal pngcairo size 900,600 font ',11'\n"
     << "set output '" << dir << "/fig13.png'\n"
     << "set datafile separator ','\n"
     << "set title 'Fig. 13: Ds vs joint inclination, one set of joints (c " << c / 1e6
     << " MPa, phi 30 deg), alpha 45 deg'\n"
     << "set xlabel 'joint inclination theta (deg)'\nset ylabel 'critical depth Ds (m)'\n"
     << "set key left top\nset grid\nset xrange [48:82]\nset yrange [0:*]\n"
     << "eq9(t) = 2*" << c << "/(" << example::unit_weight << "*cos(t*pi/180)**2*(tan(t*pi/180)-"
     << tp << "))\n"
     << "plot eq9(x) with lines lw 2 lc rgb 'gray40' title 'LEM, Eq. 9', 0.95*eq9(x) with lines "
        "dt 2 lc rgb 'gray60' title 'Eq. 9 - 5 %', '"
     << dir
     << "/fig13.csv' skip 1 using 1:4 with points pt 4 ps 1.5 lc rgb 'gray20' "
        "title 'LEM, clipped polygon of the same slope', '' skip 1 using 1:2 with linespoints pt "
        "7 ps 1.3 lw 2 lc rgb 'red' title 'fdem DEM (last stable depth)'\n";
  example::gnuplot(dir + "/fig13.gp", gp.str());

  std::cout
      << "\nFig. 13 (one set of joints: set 1 c " << c / 1e6
      << " MPa, phi 30 deg, sigma_t 0.6 MPa; sets 2, 3 intact rock; alpha 45 deg; plane "
         "strain, "
      << d.spacing << " m blocks clipped to the section, vertical columns, step " << d.step
      << " m, resolution " << d.resolution << " m; "
      << (mode == sweep::parallelism::across_points ? "thetas in parallel"
                                                    : "every thread inside each depth")
      << ")\n"
      << "paper: DEM and Eq. 9 'almost identical'. 'moved mass F' = rigid-block LEM of the "
         "blocks the stage closing the bracket moved (each displaced over a tenth of that stage's "
         "largest displacement), sliding on set 1 with no strength on its intact boundary.\n";
  t.print();
  std::cout << "CSV " << dir << "/fig13.csv, plot " << dir << "/fig13.png\n"
            << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fig13: " << e.what() << "\n";
  return 2;
}
