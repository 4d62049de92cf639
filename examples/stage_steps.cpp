// Steps per stage of a progressive excavation, by damping policy: the Table 1 theta 65 deg slope
// (three sets of joints, 2525 blocks, the slope examples' settings: clipped cells, density
// scaling, energy windows of 1000 steps), vertical columns in 1 m stages from 0 m until the
// first stage that is not stable. Step counts are exact (fdem is deterministic), so they compare
// policies on a loaded machine; the lowest mode is measured twice: by the static-deflection
// Rayleigh quotient of the slope settled under gravity (omega^2 = W.u / u.M u with the real
// masses) and by the adaptive policy's running estimate at the end of each stage.
//   stage_steps [local|adaptive|viscous] [max_depth_m] [viscous c 1/s | adaptive refresh steps]
#include "common/slope_support.hpp"

#include "fdem/damping/adaptive_damping.hpp"
#include "fdem/lem/plane_failure.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

using namespace fdem;

namespace {

template <class Damping> void run(const char* name, Damping damping, int max_depth) {
  const double alpha = deg(45), theta = deg(65);
  const auto j = example::joint(0.2, 30, 0.6);
  const auto eq9 =
      lem::critical_depth_triangle(alpha, theta, example::strength(j), example::unit_weight);
  const auto g = slope_geometry::holding_triangle(alpha, theta, eq9.depth);
  const example::dem_settings d;
  relax_options ro;
  ro.energy_window_steps = d.energy_window_steps;
  auto sm = example::build(example::scene(g, 65, j, 3, d), d, ro);
  dynamic_relaxation<mohr_coulomb_law, Damping> st(mohr_coulomb_law{}, damping);
  long total = 0;
  for (int k = 0; k <= max_depth; ++k) {
    const cut c = k == 0 ? cut{-1e300, 1e300} : excavation_procedure::vertical().at(g, k);
    const auto r = k == 0 ? run_start(sm, st, ro, d.start) : run_stage(sm, st, k, c, ro);
    total += r.relax.steps;
    double omega = 0;
    if constexpr (detail::is_adaptive_damping<Damping>::value) omega = st.damping.omega_estimate();
    std::printf("%s depth %d m: %s, %ld steps (dt %.4g s, omega estimate %.3g rad/s)\n", name, k,
                to_string(r.relax.verdict), r.relax.steps, r.relax.dt, omega);
    if (k == 0) {
      const auto& m = sm.model;
      double wu = 0, mu = 0;
      for (int b : m.free_blocks()) {
        const auto u = m.displacement(b); // (y, z) in plane strain
        wu -= m.real_mass(b) * sm.scene.gravity * u.y();
        mu += m.real_mass(b) * u.squaredNorm();
      }
      const double w = std::sqrt(wu / mu);
      std::printf("settled slope, %d blocks: static-deflection Rayleigh quotient omega %.4g rad/s "
                  "(%.3g Hz), 1 / (omega dt) = %.0f steps\n",
                  m.num_blocks(), w, w / (2 * 3.141592653589793), 1.0 / (w * r.relax.dt));
    }
    if (r.relax.verdict != verdict::stable) break;
  }
  std::printf("%s: %ld steps in all\n", name, total);
}

} // namespace

int main(int argc, char** argv) {
  const std::string policy = argc > 1 ? argv[1] : "local";
  const int max_depth = argc > 2 ? std::atoi(argv[2]) : 60;
  if (policy == "local") {
    run("local", local_damping{}, max_depth);
  } else if (policy == "adaptive") {
    adaptive_damping a;
    if (argc > 3) a.refresh_steps = std::atoi(argv[3]);
    run("adaptive", a, max_depth);
  } else if (policy == "viscous" && argc > 3) {
    run("viscous", viscous_damping::for_mode(0.5 * std::atof(argv[3])), max_depth);
  } else {
    std::fprintf(stderr,
                 "usage: stage_steps [local|adaptive|viscous C] [max_depth_m] [C|refresh]\n");
    return 2;
  }
}
