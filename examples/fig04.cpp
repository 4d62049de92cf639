// Fig. 4: slip points (lump points at the Coulomb limit) at excavation depths 30 m and 35 m of
// Sect. 4.1's case (alpha 45, theta 65 deg, set 1 joints c 0.13 MPa, phi 30 deg, sigma_t 0.6 MPa;
// sets 2 and 3 intact rock), vertical columns every 1 m.
#include "common/slope_support.hpp"

#include <iostream>

using namespace fdem;

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  const auto opt = example::parse(argc, argv, "fig04");
  example::apply_threads(opt);
  const double step = opt.quick ? 5.0 : 1.0;
  example::dem_settings d;
  const auto s = example::sect41_scene(d);
  relax_options relax;
  auto sm = example::build(s, d, relax);
  const std::string dir = opt.out;

  struct snapshot {
    double depth;
    verdict v;
    int slipping, points;
  };
  std::vector<snapshot> shots;
  const auto plan = excavation_procedure::vertical().plan(s.geometry, step, 35.0);
  example::run_stages(sm, plan, relax, -1, [&](const stage_record& r, const auto& m) {
    std::cout << "D " << example::fixed(r.depth) << " m: " << to_string(r.relax.verdict) << ", "
              << r.relax.slipping_points.size() << " slip points\n";
    for (const double at : {30.0, 35.0})
      if (std::abs(r.depth - at) < 1e-9) {
        const std::string base = dir + "/fig04_slip_" + std::to_string(static_cast<int>(at));
        example::slip_plot(m, s.geometry, base,
                           "Fig. 4: slip points at D = " + example::fixed(at, 0) + " m (" +
                               to_string(r.relax.verdict) + "), alpha 45, theta 65, c 0.13 MPa");
        shots.push_back({at, r.relax.verdict, static_cast<int>(r.relax.slipping_points.size()),
                         m.num_active_contacts() * 2});
      }
  });

  std::cout << "\nFig. 4 (Sect. 4.1 case; plane strain, 2 m blocks clipped to the section, "
               "vertical columns every "
            << step << " m)\n";
  example::text_table t{{"D [m]", "paper", "fdem verdict", "fdem slip points / lump points"}, {}};
  for (const auto& sh : shots)
    t.add({example::fixed(sh.depth, 0),
           sh.depth < 32 ? "slip points in the upper part, no through-going surface"
                         : "slip points almost form the sliding surface; slides",
           to_string(sh.v), std::to_string(sh.slipping) + " / " + std::to_string(sh.points)});
  t.print();
  std::cout << "CSVs " << dir << "/fig04_slip_30.csv, " << dir << "/fig04_slip_35.csv; plots "
            << dir << "/fig04_slip_30.png, " << dir << "/fig04_slip_35.png\n"
            << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fig04: " << e.what() << "\n";
  return 2;
}
