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
  SECTION("adaptive") { check_incline(fdem::adaptive_damping{}); }
}

TEST_CASE("adaptive damping estimates the lowest frequency of a block on its bed", "[damping]") {
  // A b x h block on a flat bonded bed under gravity: the load is symmetric, so only the
  // vertical mode moves, omega^2 = kn b / m (two corner points of area b/2, plane strain per
  // metre). The Rayleigh quotient of that one-mode motion is omega^2 exactly; 1e-6 allows the
  // force sums' rounding over the last window of a settled block.
  one_thread single;
  const double b = 1.0, h = 0.5, kn = 1e9, ks = 0.4e9;
  model2 m = block_on_base(b, h, joint(40, kn, ks, 1e6, 1e6), 0.0);
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::adaptive_damping> st;
  st.damping.max_coefficient = 1e4; // the default clamp 1000/s is below this block's 2 omega
  const auto r = relax_checked(st, m, {});
  REQUIRE(r.verdict == verdict::stable);
  const double omega = std::sqrt(kn * b / (rho * b * h));
  CHECK(st.damping.omega_estimate() == Approx(omega).epsilon(1e-6));
  CHECK(st.damping.coefficient() == Approx(2 * omega).epsilon(1e-6));
  // Critically damped, the decay from the first step's unbalance (the full weight) to the
  // tolerance 1e-5 takes about ln(1e5) / omega: 11.5 / omega plus the first window of 10 steps
  // undamped, and the checks every 20 steps. Local damping 0.8 takes several times that.
  const double steps_ideal = std::log(1e5) / omega / r.dt;
  CHECK(r.steps < 3 * steps_ideal + 40);
  model2 m2 = block_on_base(b, h, joint(40, kn, ks, 1e6, 1e6), 0.0);
  local_stepper st_local;
  CHECK(relax_checked(st_local, m2, {}).steps > r.steps);
}

TEST_CASE("adaptive damping: bad settings are refused, naming the field", "[damping]") {
  model2 m = block_on_base(1.0, 0.5, joint(40, 1e9, 0.4e9, 1e6, 1e6), 0.0);
  auto refused = [&](auto edit, const char* field) {
    fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::adaptive_damping> st;
    edit(st.damping);
    CHECK_THROWS_WITH(st.do_steps(m, 1e-5, 1), Catch::Contains(field));
  };
  refused([](auto& d) { d.ratio = 0; }, "adaptive_damping.ratio");
  refused([](auto& d) { d.refresh_steps = 0; }, "adaptive_damping.refresh_steps");
  refused([](auto& d) { d.min_coefficient = -1; }, "adaptive_damping.min_coefficient");
  refused([](auto& d) { d.max_coefficient = NAN; }, "adaptive_damping.max_coefficient");
  refused([](auto& d) { d.initial_coefficient = INFINITY; },
          "adaptive_damping.initial_coefficient");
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

namespace {

/// The tilted block of the slide cases: beta 35 deg on a cohesionless 30 deg bed, so the bed
/// slips and the drive per unit mass is g (sin beta - cos beta tan phi) = 0.987 m/s^2.
struct sliding_block {
  double b = 1.0, h = 0.5, beta = deg(35), phi = 30;
  double drive() const { return g * (std::sin(beta) - std::cos(beta) * std::tan(deg(phi))); }
  model2 make() const { return block_on_base(b, h, joint(phi), beta); }
};

} // namespace

TEST_CASE("viscous damping: a slide at its terminal speed fails as a sustained slide, long before "
          "it has moved the failure distance, and only within the step budget",
          "[damping][relax]") {
  one_thread single;
  const sliding_block s;
  const double c = 200.0; // 1/s: terminal speed drive / c = 4.9 mm/s
  fdem::relax_options opt;
  opt.energy_window_steps = 500;
  opt.max_steps = 400000;
  SECTION("the slide is called failed after energy_windows windows of sustained pace") {
    model2 m = s.make();
    fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::viscous_damping> st;
    st.damping.mass_coefficient = c;
    const auto r = relax_checked(st, m, opt);
    REQUIRE(r.verdict == verdict::failed);
    CHECK_THAT(r.reason, Catch::Contains("sustained slide"));
    // The sliding bed carries exactly N tan(phi), so the block's down-slope acceleration is
    // drive - c v and the semi-implicit update's fixed point is v = drive / c exactly; the
    // elastic start-up decays as exp(-c t / 2) and has died out long before (t c > 100):
    // 1e-6 is round-off of the rotation's small coupling, nowhere near the transient.
    const double t = static_cast<double>(r.steps) * r.dt;
    REQUIRE(t * c > 100);
    CHECK(m.velocity(1).norm() == Approx(s.drive() / c).epsilon(1e-6));
    // The failure distance (10 % of the block's 0.5 m) would take 0.05 m / 4.9 mm/s = 10 s;
    // the criterion needs one window to start and energy_windows windows of sustained pace
    // (plus the check interval's rounding).
    const double fail_dist = 0.1 * s.h;
    CHECK(r.max_displacement < 0.5 * fail_dist);
    CHECK(r.steps <= (opt.energy_windows + 2) * opt.energy_window_steps);
    CHECK(static_cast<double>(r.steps) < 0.2 * fail_dist / (s.drive() / c) / r.dt);
  }
  SECTION("a slide the budget cannot carry to the failure distance is undecided, as the budget "
          "would have it, and said so early") {
    // 3,000 steps at 4.9 mm/s cover under the 0.05 m, and a steady pace never comes to rest:
    // the budget's verdict is undecided, so the criteria say so once the pace is known.
    opt.max_steps = 3000;
    auto run = [&](int energy_windows) {
      model2 m = s.make();
      fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::viscous_damping> st;
      st.damping.mass_coefficient = c;
      fdem::relax_options o = opt;
      o.energy_windows = energy_windows;
      return relax_checked(st, m, o);
    };
    const auto budget = run(0); // no window criterion: the budget decides
    CHECK(budget.verdict == verdict::undecided);
    CHECK(budget.steps == opt.max_steps);
    CHECK(budget.max_displacement < 0.1 * s.h);
    const auto r = run(opt.energy_windows);
    CHECK(r.verdict == verdict::undecided);
    CHECK_THAT(r.reason, Catch::Contains("steady creep"));
    CHECK(r.steps < opt.max_steps);
  }
  SECTION("a creep far too slow for a long budget ends undecided after a few windows") {
    // c = 20,000/s: 0.049 mm/s, so the 400,000-step budget (a few hundred seconds) covers a
    // fraction of the 0.05 m; the stage ends as soon as the steady pace is established.
    model2 m = s.make();
    fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::viscous_damping> st;
    st.damping.mass_coefficient = 100 * c;
    const auto r = relax_checked(st, m, opt);
    REQUIRE(r.verdict == verdict::undecided);
    CHECK_THAT(r.reason, Catch::Contains("steady creep"));
    CHECK(static_cast<double>(r.max_displacement) +
              s.drive() / (100 * c) * static_cast<double>(opt.max_steps - r.steps) * r.dt <
          0.1 * s.h);
    CHECK(r.steps <= (opt.energy_windows + 2) * opt.energy_window_steps);
    CHECK(m.velocity(1).norm() == Approx(s.drive() / (100 * c)).epsilon(1e-6));
  }
  SECTION("a block held by friction is stable under the same damping") {
    sliding_block held = s;
    held.beta = deg(25); // below phi: the bed sticks
    model2 m = held.make();
    fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::viscous_damping> st;
    st.damping.mass_coefficient = c;
    CHECK(relax_checked(st, m, opt).verdict == verdict::stable);
  }
  SECTION("adaptive damping: the same slide, the same verdict") {
    // The slide has no stiffness, so the estimate keeps the start-up's coefficient or less and
    // the block may reach the failure distance first: either way, failed.
    model2 m = s.make();
    fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::adaptive_damping> st;
    CHECK(relax_checked(st, m, opt).verdict == verdict::failed);
  }
  SECTION("local damping does not use it: its slide accelerates at 0.2 of the drive") {
    model2 m = s.make();
    local_stepper st;
    const auto r = relax_checked(st, m, opt);
    REQUIRE(r.verdict == verdict::failed);
    CHECK_THAT(r.reason, !Catch::Contains("sustained slide"));
  }
}

TEST_CASE("the slide projection: a creep slowing geometrically adds its series, a steady or "
          "faster slide its last gain per window; a pace falling by r rests after log(excess) / "
          "-log(r) windows",
          "[damping][relax]") {
  using fdem::detail::projected_displacement;
  CHECK(projected_displacement(1.0, 0.5, 1.0, 3) == Approx(1.0 + 0.25 + 0.125 + 0.0625));
  CHECK(projected_displacement(1.0, 0.2, 0.2, 10) == Approx(3.0));
  CHECK(projected_displacement(1.0, 0.4, 0.2, 10) == Approx(5.0));
  CHECK(projected_displacement(1.0, -0.1, 0.2, 10) == 1.0); // moving back: nothing projected
  CHECK(projected_displacement(1.0, 0.1, 0.0, 10) == 1.0);  // one gain: nothing to compare
  CHECK(projected_displacement(1.0, 0.1, 0.2, 0) == 1.0);   // no budget left
  using fdem::detail::windows_to_rest;
  CHECK(windows_to_rest(1024.0, 0.5, 1.0) == Approx(10.0)); // halving the pace each window
  CHECK(std::isinf(windows_to_rest(1024.0, 0.2, 0.2)));     // a steady pace never rests
  CHECK(windows_to_rest(0.5, 0.1, 0.2) == 0.0);             // already below the tolerance
}
