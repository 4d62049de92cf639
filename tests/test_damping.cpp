// Each damping policy must relax to the same static solution: the closed-form elastic state of a
// bonded block on an incline, and the settled Sect. 4.1 slope. Damping chooses the path to
// equilibrium, never the equilibrium: a policy that changes the end state is a defect (as
// kinetic damping once was, see the second case).
#include "hard_support.hpp"

#include <fdem/fdem.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using namespace hard;
using fdem::deg;
using fdem::verdict;

namespace {

template <class Damping> void check_incline(Damping damping) {
  one_thread single;
  const double b = 1.0, h = 0.5, beta = deg(20), kn = 1e9, ks = 0.4e9;
  // Bonded bed (1 MPa cohesion and tension): no slip, so the elastic solution is exact.
  model2 m = block_on_base(b, h, joint(40, kn, ks, 1e6, 1e6), beta);
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, Damping> st(fdem::mohr_coulomb_law{}, damping);
  fdem::relax_options opt;
  opt.max_steps = 400000;
  const auto r = relax_checked(st, m, opt); // finite state, energy never rises
  REQUIRE(r.verdict == verdict::stable);
  // Closed form (corner rule, two points of area b/2): the bed carries W cos(beta) in
  // compression and W sin(beta) in shear; the shear at the patch centroid (h/2 below the
  // block's centroid) is u_y + theta h/2; the overturning moment W sin(beta) h/2 turns the
  // block against the corner springs' kn (b/2) (b/2)^2 2.
  const double w = rho * g * b * h;
  const auto u = m.displacement(1);
  const double theta = m.rotation(1)(0);
  // 1e-4: relax's force tolerance 1e-5 times a small condition factor (kn/ks = 2.5, and the
  // rotation couples the shear and the moment).
  CHECK(u.y() == Approx(-w * std::cos(beta) / (kn * b)).epsilon(1e-4));
  CHECK(u.x() + theta * h / 2 == Approx(w * std::sin(beta) / (ks * b)).epsilon(1e-4));
  CHECK(theta == Approx(-w * std::sin(beta) * h / 2 / (kn * b * b * b / 4)).epsilon(1e-4));
  CHECK(m.slipping_points().empty());
}

} // namespace

TEST_CASE("every damping policy relaxes a bonded incline block to the elastic closed form",
          "[damping]") {
  SECTION("local") { check_incline(fdem::local_damping{}); }
  SECTION("kinetic") { check_incline(fdem::kinetic_damping{}); }
  SECTION("viscous, critical for the normal mode") {
    // omega of the block on its bed: sqrt(kn b / m) per unit length of plane strain.
    const double omega = std::sqrt(1e9 * 1.0 / (rho * 0.5));
    check_incline(fdem::viscous_damping::for_mode(omega));
  }
}

TEST_CASE("kinetic damping settles the Sect. 4.1 slope like local damping", "[damping]") {
  // Regression: kinetic damping used to zero the velocities after the step that passed the
  // kinetic-energy peak without taking that step back, so the shear springs (incremented by
  // v dt) never saw that step's displacement: a frictionless slip at every reset. The slope
  // crept 0.7 mm per 2000 steps with its energy rising to +1e5 J/m and never settled. Backing
  // up to the peak keeps springs and positions consistent. Both policies settle to an elastic
  // sag of about 0.53 mm (measured: 0.530 mm local, 0.529 mm kinetic; friction makes the end
  // state path-dependent at the micrometre level), so 5 % between them is the check.
  fdem::slope_scene scene; // alpha 45, theta 65, 2 m blocks: 736 blocks
  auto local = fdem::make_slope_model<fdem::plane_strain>(scene);
  auto kinetic = fdem::make_slope_model<fdem::plane_strain>(scene);
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st_local;
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::kinetic_damping> st_kinetic;
  fdem::relax_options opt;
  opt.max_steps = 100000; // both settle in a few thousand steps
  const auto rl = relax_checked(st_local, local.model, opt);
  const auto rk = relax_checked(st_kinetic, kinetic.model, opt);
  REQUIRE(rl.verdict == verdict::stable);
  REQUIRE(rk.verdict == verdict::stable);
  CHECK(rk.max_displacement == Approx(rl.max_displacement).epsilon(0.05));
  CHECK(rk.max_displacement < 1e-3);
}
