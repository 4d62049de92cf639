// Fig. 6 (Sect. 4.2): the horizontal-layer procedure on Sect. 4.1's case beside the vertical
// columns: each procedure's critical depth, the slip points where the horizontal layers fail,
// and the set-1 cohesion the horizontal procedure needs to reach the vertical procedure's depth
// (the paper: the layers fail at 30 m, and reach 35 m with c = 0.25 MPa), found by bisection.
#include "common/slope_support.hpp"

#include <iostream>

using namespace fdem;

namespace {

/// Whether `procedure` stands at every stage down to `depth` with set-1 cohesion c [MPa].
bool stands(const excavation_procedure& procedure, double c_mpa, double depth,
            const example::dem_settings& d) {
  return !example::critical_depth(example::sect41_scene(d, c_mpa), d, procedure, depth)
              .result.found;
}

/// The least set-1 cohesion [MPa] (to `tol`) with which the procedure stands down to `depth`,
/// by bisection above c0 (c0 itself when it stands); `trials` counts the runs.
double cohesion_needed(const excavation_procedure& procedure, double depth, double c0, double tol,
                       const example::dem_settings& d, int& trials) {
  ++trials;
  if (stands(procedure, c0, depth, d)) return c0;
  double lo = c0, hi = c0;
  do {
    lo = hi, hi *= 1.5, ++trials;
  } while (!stands(procedure, hi, depth, d) && hi < 2.0);
  while (hi - lo > tol) {
    const double mid = 0.5 * (lo + hi);
    ++trials;
    (stands(procedure, mid, depth, d) ? hi : lo) = mid;
  }
  return hi;
}

} // namespace

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  std::string final_text, tol_text;
  const auto opt = example::parse_with(
      argc, argv, "fig06",
      {{"--final", "m, final depth of the horizontal layers (default 35, Figs. 3-6)", &final_text,
        example::positive("m")},
       {"--c-tolerance", "MPa, bracket of the cohesion bisection (default 0.005)", &tol_text,
        example::positive("MPa")}});
  example::apply_threads(opt);
  const double final_depth = final_text.empty() ? 35.0 : example::number("--final", final_text);
  const double c_tol =
      tol_text.empty() ? (opt.quick ? 0.02 : 0.005) : example::number("--c-tolerance", tol_text);
  // Coarse stages every 4 m, then a march every metre from three coarse stages before the last
  // stable one (a bisection can jump over the depths where a freshly exposed plane fails).
  example::dem_settings d;
  d.resolution = opt.quick ? 2.0 : 1.0;
  const double c0 = 0.13;
  const std::string dir = opt.out;

  const auto vertical = example::critical_depth(example::sect41_scene(d, c0), d);
  const auto horizontal_proc = excavation_procedure::horizontal(final_depth);
  const auto horizontal = example::critical_depth(example::sect41_scene(d, c0), d, horizontal_proc);
  std::cout << "vertical columns: Ds " << example::fixed(vertical.ds()) << " m ("
            << vertical.result.reason << ")\nhorizontal layers to " << final_depth << " m: Ds "
            << example::fixed(horizontal.ds()) << " m (" << horizontal.result.reason << ")\n";

  example::csv out("procedure,ds_m");
  out.row("vertical_column", vertical.ds());
  out.row("horizontal_layer", horizontal.ds());
  out.write(dir + "/fig06.csv");

  // Slip points of the first failed horizontal layer (the paper's Fig. 6), rerun from the last
  // stable state that find_critical_depth leaves.
  {
    const auto s = example::sect41_scene(d, c0);
    critical_depth_options o;
    o.procedure = horizontal_proc;
    o.step = d.step;
    o.resolution = d.resolution;
    o.refine = critical_depth_options::march;
    o.march_back = d.march_back;
    auto sm = example::build(s, d, o.relax);
    example::stepper st;
    const auto r = find_critical_depth(sm, st, o);
    const double at = r.found ? r.failed_depth : r.depth;
    if (r.found) run_stage(sm, st, at, horizontal_proc.at(s.geometry, at), o.relax);
    example::slip_plot(sm.model, s.geometry, dir + "/fig06_slip",
                       "Fig. 6: slip points, horizontal layers to " +
                           example::fixed(final_depth, 0) + " m, at layer depth " +
                           example::fixed(at) + " m (" + (r.found ? "failed" : "stable") + ")");
  }

  // The cohesion the layers need to reach the vertical procedure's depth (the layers cut to
  // that depth), and, as the paper puts it, the cohesion each procedure needs to reach 35 m.
  const double target = vertical.ds();
  int trials = 0;
  const double c_needed =
      std::isfinite(target) && target > 0
          ? cohesion_needed(excavation_procedure::horizontal(target), target, c0, c_tol, d, trials)
          : NAN;
  const double c_h35 = cohesion_needed(horizontal_proc, final_depth, c0, c_tol, d, trials);
  const double c_v35 =
      cohesion_needed(excavation_procedure::vertical(), final_depth, c0, c_tol, d, trials);

  std::cout << "\nFig. 6 / Sect. 4.2 (Sect. 4.1 case; plane strain, 2 m blocks clipped to the "
               "section, stages every "
            << d.step << " m, then every " << d.resolution << " m near the failure)\n";
  example::comparison c;
  c.add("Ds, vertical columns [m]", 35, vertical.ds());
  c.add("Ds, horizontal layers [m]", 30, horizontal.ds());
  c.add("c for the layers to reach vertical Ds [MPa]", 0.25, c_needed);
  c.add("c for the layers to reach the cut [MPa]", 0.25, c_h35);
  c.add("c for the columns to reach the cut [MPa]", 0.13, c_v35);
  c.print();
  std::cout << "(horizontal layers toward a final cut of " << final_depth
            << " m; the first cohesion search cuts the layers to the vertical Ds, "
            << example::fixed(target) << " m; bisection bracket " << c_tol << " MPa, " << trials
            << " runs)\n"
            << "CSV " << dir << "/fig06.csv, plot " << dir << "/fig06_slip.png\n"
            << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fig06: " << e.what() << "\n";
  return 2;
}
