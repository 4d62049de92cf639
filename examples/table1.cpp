// Table 1: critical excavation depth and factor of safety by DEM and LEM with three sets of joints
// (every set a joint: c 0.2 MPa, phi 30 deg) at theta 60, 65, 70, 75 deg. Each theta gets a slope
// tall enough to hold the triangular wedge of Eq. 9, so the LEM row is the LEM of the DEM's slope.
#include "common/slope_support.hpp"

#include <iostream>
#include <sstream>

using namespace fdem;

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  std::string tensile = "0.6", resolution, step, thetas_text, parallel_mode = "auto",
              damping = "local";
  const auto opt = example::parse_with(
      argc, argv, "table1",
      {{"--tensile", "MPa, tensile strength of the joints (default 0.6, the Sect. 4.1 joint's)",
        &tensile, example::non_negative("MPa")},
       {"--resolution", "m, final depth bracket (default 1; 2 with --quick)", &resolution,
        example::positive("m")},
       {"--step",
        "m, coarse stage step before marching at the resolution (default: the "
        "resolution, i.e. no coarse stages)",
        &step, example::positive("m")},
       {"--theta", "comma-separated joint inclinations [deg] (default 60,65,70,75)", &thetas_text,
        example::number_list(example::number_in(0, 90, true, true, "deg"))},
       example::parallel_option(&parallel_mode),
       example::damping_option(&damping)});
  example::apply_threads(opt);
  example::dem_settings d;
  d.adaptive_damping = damping == "adaptive";
  d.resolution =
      resolution.empty() ? (opt.quick ? 2.0 : 1.0) : example::number("--resolution", resolution);
  // Stages every `resolution` metres (the progressive excavation): with three sets of joints the
  // verdict near the limit depends on the path, and a march from coarse stages gave 43 instead of
  // 40 m at theta 60 deg (docs/REPRODUCTION.md).
  d.step = step.empty() ? d.resolution : example::number("--step", step);
  const auto j = example::joint(0.2, 30, example::number("--tensile", tensile));
  const auto st = example::strength(j);
  const double alpha = deg(45);
  std::vector<double> thetas =
      opt.quick ? std::vector<double>{60, 75} : std::vector<double>{60, 65, 70, 75};
  if (!thetas_text.empty()) thetas = example::numbers("--theta", thetas_text);
  const double paper_dem[] = {31, 32, 36.5, 44}, paper_lem[] = {52.4, 54, 59, 71.5},
               paper_fos[] = {1.46, 1.50, 1.49, 1.53};

  example::csv out("theta_deg,ds_dem_m,ds_lem_m,fos_lem_at_dem_depth");
  example::text_table t{{"theta [deg]", "paper DEM [m]", "fdem DEM [m]", "bracket [m]",
                         "paper LEM [m]", "fdem LEM Eq. 9 [m]", "fdem DEM vs LEM",
                         "paper F at DEM depth", "fdem F at DEM depth", "slope H x Y_L [m]",
                         "blocks", "moved: blocks, set 1 / other sets [m], F", "wall [s]"},
                        {}};
  // Each theta's slope and LEM first (cheap, serial), then the critical depths, in parallel
  // across thetas or one after the other (--parallel, example::run_jobs).
  const std::size_t n = thetas.size();
  std::vector<lem::critical_depth> eq9s(n);
  std::vector<slope_geometry> geometries(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double th = thetas[i];
    eq9s[i] = lem::critical_depth_triangle(alpha, deg(th), st, example::unit_weight);
    geometries[i] = slope_geometry::holding_triangle(alpha, deg(th), eq9s[i].depth);
    const auto& g = geometries[i];
    const auto geo =
        lem::critical_depth_polygon(g.lem_slope(), g.base, deg(th), st, example::unit_weight);
    if (!geo.exists || geo.mode != lem::wedge_case::triangle)
      throw std::runtime_error("table1: the slope for theta " + std::to_string(th) +
                               " does not hold a triangular wedge: " + geo.reason);
  }
  std::vector<example::dem_depth> depths(n);
  std::vector<double> walls(n, 0.0), cost(n);
  for (std::size_t i = 0; i < n; ++i)
    cost[i] = geometries[i].height() * geometries[i].width;
  const auto mode = example::run_jobs(n, cost, parallel_mode, [&](std::size_t i) {
    const example::stopwatch point;
    try {
      depths[i] = example::critical_depth(example::scene(geometries[i], thetas[i], j, 3, d), d);
    } catch (const std::exception& e) {
      throw std::runtime_error("theta " + std::to_string(thetas[i]) + ": " + e.what());
    }
    walls[i] = point.seconds();
    std::ostringstream line;
    line << "theta " << thetas[i] << " deg done: Ds " << example::fixed(depths[i].ds()) << " m ("
         << depths[i].result.reason << "), " << depths[i].result.stages << " stages, " << walls[i]
         << " s\n";
    example::say(line.str());
  });

  for (std::size_t i = 0; i < n; ++i) {
    const double th = thetas[i];
    const auto& eq9 = eq9s[i];
    const auto& g = geometries[i];
    const auto& r = depths[i];
    const double wall = walls[i];
    const double ds = r.ds();
    // Eq. 8 at the DEM's depth (the paper's third row); the wedge is a triangle there.
    const double fos =
        ds > 0 ? lem::factor_of_safety_triangle(alpha, deg(th), ds, st, example::unit_weight) : NAN;
    out.row(th, ds, eq9.depth, fos);
    const auto k = static_cast<std::size_t>((th - 60) / 5 + 0.5);
    const bool paper = k < 4 && std::abs(th - (60 + 5.0 * static_cast<double>(k))) < 1e-9;
    t.add(
        {example::fixed(th, 0), paper ? example::fixed(paper_dem[k]) : "-", example::fixed(ds),
         "[" + example::fixed(r.result.depth) + ", " + example::fixed(r.result.failed_depth) + "]",
         paper ? example::fixed(paper_lem[k]) : "-", example::fixed(eq9.depth),
         example::percent(ds, eq9.depth), paper ? example::fixed(paper_fos[k], 2) : "-",
         example::fixed(fos, 2), example::fixed(g.height(), 0) + " x " + example::fixed(g.width, 0),
         std::to_string(r.blocks), example::moved_text(r.moved), example::fixed(wall, 1)});
  }
  const std::string dir = opt.out;
  out.write(dir + "/table1.csv");

  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,600 font ',11'\n"
     << "set output '" << dir << "/table1.png'\n"
     << "set datafile separator ','\n"
     << "set title 'Table 1: three sets of joints (c 0.2 MPa, phi 30 deg, sigma\\_t "
     << j.tensile_strength / 1e6 << " MPa), alpha 45 deg'\n"
     << "set xlabel 'joint inclination theta (deg)'\nset ylabel 'critical depth Ds (m)'\n"
     << "set key left top\nset grid\nset xrange [57:78]\nset yrange [0:80]\n"
     << "plot '" << dir
     << "/table1.csv' skip 1 using 1:2 with linespoints pt 7 ps 1.3 lw 2 lc rgb 'red' title "
        "'fdem DEM', '' skip 1 using 1:3 with linespoints pt 4 ps 1.3 lw 2 lc rgb 'blue' title "
        "'fdem LEM (Eq. 9)', '-' using 1:2 with linespoints pt 5 ps 1.3 dt 2 lc rgb 'black' title "
        "'paper DEM', '-' using 1:2 with linespoints pt 9 ps 1.3 dt 3 lc rgb 'gray40' title "
        "'paper LEM'\n"
     << "60,31\n65,32\n70,36.5\n75,44\ne\n60,52.4\n65,54\n70,59\n75,71.5\ne\n";
  example::gnuplot(dir + "/table1.gp", gp.str());

  std::cout
      << "\nTable 1 (three sets of joints: c 0.2 MPa, phi 30 deg, sigma_t "
      << j.tensile_strength / 1e6
      << " MPa; alpha 45 deg; plane strain, 2 m blocks clipped to the section, vertical "
         "columns, step "
      << d.step << " m, resolution " << d.resolution << " m; "
      << (mode == sweep::parallelism::across_points
              ? "thetas in parallel on " + std::to_string(parallel::max_threads()) + " threads"
              : "every thread inside each depth")
      << "). F = Eq. 8 at the DEM depth (the paper's LEM factor of safety row). 'moved' = "
         "the blocks the stage closing the bracket moved, their boundary on set 1 and on "
         "sets 2-3, and the rigid-block F of sliding on set 1 with no strength on sets 2-3.\n";
  t.print();
  std::cout << "CSV " << dir << "/table1.csv, plot " << dir << "/table1.png\n"
            << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "table1: " << e.what() << "\n";
  return 2;
}
