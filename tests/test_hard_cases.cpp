// The hard-case stability suite, part 1: materials, contrasts and geometry. Every case
// checks that no NaN or Inf appears anywhere in the state, that the energy never grows beyond
// the leapfrog bound of hard_support.hpp (damped or frictional runs: sinks only), and that relax
// reaches the right verdict within its step budget. Part 2 (test_hard_cases_time.cpp) covers
// free flight, breakage, removal, toppling, long undamped runs, the time step and float.
#include "hard_support.hpp"

#include <fdem/fdem.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace hard;
using fdem::deg;
using fdem::verdict;

TEST_CASE("a stiffness contrast of 1e6 between neighbouring contacts relaxes to the elastic "
          "solution",
          "[hard]") {
  one_thread single;
  // A column: fixed base, block 1 on a stiff contact (kn 1e13 Pa/m), block 2 on block 1 on a
  // soft one (kn 1e7 Pa/m). Edge tags pick the material: a contact takes the tag of its lower
  // block's edge, so block 1's top edge carries the soft material 1.
  const fdem::joint_material stiff = joint(30, 1e13, 0.4e13), soft = joint(30, 1e7, 0.4e7);
  model2 m(
      {rect(-1, -1, 2, 0, 0), {fdem::rectangle(0, 0, 1, 1), {0, 0, 1, 0}}, rect(0, 1, 1, 2, 1)},
      {stiff, soft}, rho);
  m.fix(0);
  REQUIRE(m.num_contacts() == 2);
  REQUIRE(m.contact_material(0) == 0); // base - block 1: stiff
  REQUIRE(m.contact_material(1) == 1); // block 1 - block 2: soft
  local_stepper st;
  const auto r = relax_checked(st, m);
  REQUIRE(r.verdict == verdict::stable);
  // Closed form: each contact carries the weight above it, W = rho g per metre of width.
  const double w = rho * g;
  const double u1 = -2 * w / 1e13, u2 = u1 - w / 1e7;
  // relax stops at an unbalanced force below 1e-5 of the mean weight: the soft spring's force,
  // and so u2 - u1, is within ~1e-5 relative; 1e-4 leaves room for the kinetic ratio's share.
  CHECK(m.displacement(2).y() == Approx(u2).epsilon(1e-4));
  // The stiff spring's compression (5e-9 m) is a 1e-6 part of u2: checked to 1e-5 of u2, i.e.
  // block 1 is not dragged along by the soft block's oscillation.
  CHECK(std::abs(m.displacement(1).y() - u1) < 1e-5 * std::abs(u2));
}

TEST_CASE("kn/ks from 100 to 0.01: a block on an incline relaxes to its elastic displacements",
          "[hard]") {
  one_thread single;
  const double b = 1.0, h = 0.5, beta = deg(20);
  for (double ratio : {100.0, 10.0, 1.0, 0.1, 0.01}) {
    INFO("kn/ks = " << ratio);
    const double kn = 1e9, ks = kn / ratio;
    {
      // Cohesionless bed: the block slips a little while the normal force builds up (no
      // normal force, no friction at step 0) and then holds: stable, far from failing.
      model2 m = block_on_base(b, h, joint(40, kn, ks), beta);
      local_stepper st;
      const auto r = relax_checked(st, m);
      REQUIRE(r.verdict == verdict::stable);
      CHECK(r.max_displacement < 1e-3);
    }
    // Bonded bed (1 MPa cohesion and tension): no slip, so the elastic solution is exact.
    model2 m = block_on_base(b, h, joint(40, kn, ks, 1e6, 1e6), beta);
    local_stepper st;
    const auto r = relax_checked(st, m);
    REQUIRE(r.verdict == verdict::stable);
    // Closed form (corner rule, two points of area b/2): the bed carries W cos(beta) in
    // compression and W sin(beta) in shear, the shear at the patch centroid (0, -h/2 from the
    // block's centroid) is u_y + theta h/2.
    const double w = rho * g * b * h;
    const auto u = m.displacement(1);
    const double theta = m.rotation(1)(0);
    const double shear = u.x() + theta * h / 2;
    // The overturning moment W sin(beta) h/2 against the corner springs' kn (b/2) (b/2)^2 2.
    const double theta_exact = -w * std::sin(beta) * h / 2 / (kn * b * b * b / 4);
    // Same 1e-4 as above: relax's force tolerance 1e-5 times a small condition factor.
    CHECK(u.y() == Approx(-w * std::cos(beta) / (kn * b)).epsilon(1e-4));
    CHECK(shear == Approx(w * std::sin(beta) / (ks * b)).epsilon(1e-4));
    CHECK(theta == Approx(theta_exact).epsilon(1e-4));
    CHECK(m.slipping_points().empty());
  }
}

TEST_CASE("small and large blocks in one model: 50 mm beside 2 m", "[hard]") {
  one_thread single;
  // A 2 m block and a 50 mm block side by side on a fixed base, one more 50 mm block on top of
  // the big one; the table is tilted 10 deg so that the big block leans on the small one.
  const fdem::joint_material mat = joint(30);
  model2 m({rect(-1, -1, 4, 0), rect(0, 0, 2, 2), rect(2, 0, 2.05, 0.05), rect(0.5, 2, 0.55, 2.05)},
           {mat}, rho);
  m.fix(0);
  m.set_gravity(tilted(deg(10)));
  REQUIRE(m.num_contacts() == 4); // base-big, base-small, big-small, big-top
  local_stepper st;
  const auto r = relax_checked(st, m);
  REQUIRE(r.verdict == verdict::stable);
  // The big block's elastic shear displacement is ~2e-5 m; the small one, pushed by it, moves
  // by about as much: everything stays far below the failure distance (5 mm, 10 % of 50 mm).
  for (int b = 1; b < 4; ++b)
    CHECK(m.displacement(b).norm() < 1e-4);
  // The small block beside the big one carries the push on its side: it has moved down-slope.
  CHECK(m.displacement(2).x() > 0.0);
}

TEST_CASE("thin slabs (aspect 1:50) lying and standing", "[hard]") {
  one_thread single;
  SECTION("two slabs 2 m x 40 mm stacked on a 10 deg incline stay put") {
    model2 m({rect(-1, -1, 3, 0), rect(0, 0, 2, 0.04), rect(0, 0.04, 2, 0.08)}, {joint(30)}, rho);
    m.fix(0);
    m.set_gravity(tilted(deg(10)));
    local_stepper st;
    const auto r = relax_checked(st, m);
    REQUIRE(r.verdict == verdict::stable);
    CHECK(m.slipping_points().empty());
  }
  SECTION("a standing 40 mm x 2 m slab topples at tan(beta) = b/h = 1/50, not before") {
    // Corner rule: the resultant can reach the slab's edge, so the rigid-block threshold holds.
    const double b = 0.04, h = 2.0, beta_c = std::atan(b / h);
    for (double f : {0.8, 1.25}) {
      INFO("beta = " << f << " x atan(b/h)");
      model2 m = block_on_base(b, h, joint(40), f * beta_c);
      local_stepper st;
      const auto r = relax_checked(st, m);
      REQUIRE(r.verdict == (f < 1 ? verdict::stable : verdict::failed));
      if (f > 1) CHECK(m.rotation(1)(0) < 0.0); // tipping toward +y
    }
  }
}

TEST_CASE("near-critical friction: 1e-6 rad below and above the friction angle", "[hard]") {
  one_thread single;
  // A 1 x 0.5 block on a cohesionless bed (phi 30 deg) tilted to phi -/+ 1e-6 rad: the net
  // driving force is ~1.2e-6 W, below relax's default tolerance (1e-5 W). The block starts by
  // slipping whatever the side (the bed has no normal force, so no friction, at step 0), so
  // the relaxation has to tell a slide that is dying out from one that is not. Before the
  // kinetic ratio was added both were called stable after 120 steps, with the block still
  // sliding at 0.3 mm/s (force balance is not rest: kinetic friction balances the drive).
  const double phi = deg(30);
  const long budget = 200000; // relax's default step budget
  SECTION("below: the slide dies out, the block sticks, no chatter") {
    model2 m = block_on_base(1.0, 0.5, joint(30), phi - 1e-6);
    local_stepper st;
    fdem::relax_options opt;
    opt.max_steps = budget;
    const auto r = relax_checked(st, m, opt);
    REQUIRE(r.verdict == verdict::stable);
    CHECK(r.ratio < opt.tolerance);
    CHECK(r.kinetic_ratio < opt.tolerance);
    CHECK(m.slipping_points().empty());
    // It did slide before it stuck (mm, not the failure distance of 50 mm).
    CHECK(m.displacement(1).x() > 1e-4);
    CHECK(m.displacement(1).x() < 0.05);
    // No endless chatter: 20000 more steps change no flag and move the block by < 1 nm.
    const auto before = m.displacement(1);
    std::vector<std::uint8_t> flags;
    for (int k = 0; k < 2; ++k)
      flags.push_back(m.point_flags(0, k));
    st.do_steps(m, r.dt, 20000);
    require_finite_state(m);
    for (int k = 0; k < 2; ++k)
      CHECK(m.point_flags(0, k) == flags[static_cast<std::size_t>(k)]);
    CHECK((m.displacement(1) - before).norm() < 1e-9);
  }
  SECTION("above: the slide goes on, relax says failed within the budget") {
    model2 m = block_on_base(1.0, 0.5, joint(30), phi + 1e-6);
    local_stepper st;
    fdem::relax_options opt;
    opt.max_steps = budget;
    const auto r = relax_checked(st, m, opt);
    REQUIRE(r.verdict == verdict::failed);
    CHECK(r.steps < budget);
    CHECK(r.ratio < opt.tolerance); // decided on motion, not on force
    CHECK(r.slipping_points.size() == 2);
    CHECK(m.displacement(1).x() > 0.0); // down-slope
    CHECK(m.velocity(1).x() > 0.0);
  }
  SECTION("kinetic damping: right on both sides once the tolerance is below the margin") {
    // Kinetic damping zeroes every velocity at each kinetic-energy peak, so while the block
    // still vibrates the slide is restarted from rest every few steps and the kinetic ratio
    // stays tiny: the verdict's resolution is then the force tolerance alone. At the default
    // 1e-5 the +1e-6 rad block is called stable (measured: 440 steps); with 1e-7, below the
    // 1.2e-6 margin, both sides come out right (measured: 320 and 10000 steps).
    for (double d : {-1e-6, 1e-6}) {
      INFO("phi " << (d < 0 ? "-" : "+") << " 1e-6 rad");
      model2 m = block_on_base(1.0, 0.5, joint(30), phi + d);
      fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::kinetic_damping> st;
      fdem::relax_options opt;
      opt.tolerance = 1e-7;
      opt.max_steps = budget;
      const auto r = relax_checked(st, m, opt);
      REQUIRE(r.verdict == (d < 0 ? verdict::stable : verdict::failed));
    }
  }
  SECTION("the same block 1e-2 rad either side: the easy verdicts still hold") {
    for (double d : {-1e-2, 1e-2}) {
      model2 m = block_on_base(1.0, 0.5, joint(30), phi + d);
      local_stepper st;
      const auto r = relax_checked(st, m);
      CHECK(r.verdict == (d < 0 ? verdict::stable : verdict::failed));
    }
  }
}

TEST_CASE("zero friction and zero cohesion", "[hard]") {
  one_thread single;
  SECTION("frictionless, cohesionless bed, flat: stable (nothing asks for shear)") {
    model2 m = block_on_base(1.0, 0.5, joint(0), 0.0);
    local_stepper st;
    const auto r = relax_checked(st, m);
    REQUIRE(r.verdict == verdict::stable);
  }
  SECTION("frictionless, cohesionless bed tilted 1 deg: it slides") {
    model2 m = block_on_base(1.0, 0.5, joint(0), deg(1));
    local_stepper st;
    const auto r = relax_checked(st, m);
    REQUIRE(r.verdict == verdict::failed);
    CHECK(m.displacement(1).x() > 0.0);
  }
  SECTION("frictionless bed held by cohesion alone: c b = 2 W sin(beta) stands, half fails") {
    const double b = 1.0, h = 0.5, beta = deg(20), w = rho * g * b * h;
    const double c_hold = w * std::sin(beta) / b;
    for (double f : {2.0, 0.5}) {
      INFO("c = " << f << " W sin(beta) / b");
      // Tensile strength as high as the cohesion so the bed's heel does not break open.
      model2 m = block_on_base(b, h, joint(0, 1e9, 0.4e9, f * c_hold, f * c_hold), beta);
      local_stepper st;
      const auto r = relax_checked(st, m);
      REQUIRE(r.verdict == (f > 1 ? verdict::stable : verdict::failed));
    }
  }
}

TEST_CASE("a friction angle of 89 deg holds a flat block on an 85 deg incline", "[hard]") {
  one_thread single;
  // tan(89) = 57 against tan(85) = 11.4: no slide; a 1 x 0.05 block topples only past
  // atan(20) = 87.1 deg. The bed's normal force is W cos(85) = 0.087 W.
  model2 m = block_on_base(1.0, 0.05, joint(89), deg(85));
  local_stepper st;
  const auto r = relax_checked(st, m);
  REQUIRE(r.verdict == verdict::stable);
  CHECK(m.slipping_points().empty());
  CHECK(m.displacement(1).norm() < 1e-4);
}
