// The hard-case stability suite, part 2: free flight, breakage, mass removal, toppling, a long
// undamped run, the time-step limit and single precision. Same checks as part 1
// (test_hard_cases.cpp): no NaN or Inf anywhere, energy within the leapfrog bound, the right
// verdict within the step budget.
#include "hard_support.hpp"

#include <fdem/fdem.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

using namespace hard;
using fdem::deg;
using fdem::verdict;

namespace {

/// The exact linear dynamics of a b x h block on its bed (corner rule, linear springs): DOFs
/// (u_y, u_z, theta); point k at (+-b/2, -h/2) from the centroid moves by
/// (u_y + theta h/2, u_z +- theta b/2), each with springs kn b/2 (normal) and ks b/2 (shear).
struct bed_block {
  double b, h, kn, ks;
  Eigen::Matrix3d stiffness() const {
    Eigen::Matrix3d k = Eigen::Matrix3d::Zero();
    for (double side : {-1.0, 1.0}) {
      const Eigen::Vector3d gn(0, 1, side * b / 2), gs(1, 0, h / 2);
      k += kn * b / 2 * gn * gn.transpose() + ks * b / 2 * gs * gs.transpose();
    }
    return k;
  }
  Eigen::Vector3d mass() const {
    const double m = rho * b * h;
    return {m, m, m * (b * b + h * h) / 12};
  }
  /// The largest angular frequency: sqrt of the top eigenvalue of M^-1/2 K M^-1/2.
  double omega_max() const {
    const Eigen::Vector3d s = mass().cwiseInverse().cwiseSqrt();
    const Eigen::Matrix3d a = s.asDiagonal() * stiffness() * s.asDiagonal();
    return std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(a).eigenvalues().maxCoeff());
  }
};

Eigen::Vector3d dofs(const model2& m, int b) {
  return {m.displacement(b).x(), m.displacement(b).y(), m.rotation(b)(0)};
}
Eigen::Vector3d rates(const model2& m, int b) {
  return {m.velocity(b).x(), m.velocity(b).y(), m.angular_velocity(b)(0)};
}

/// The leapfrog's exact invariant for a linear system (Stormer-Verlet's modified energy):
/// H = 1/2 v^T M v + 1/2 y_n^T K y_{n+1}, y = q - q* about the equilibrium q*, v = v_{n+1/2},
/// with the stored state q = q_{n+1} and q_n = q_{n+1} - dt v.
double leapfrog_invariant(const bed_block& bb, const Eigen::Vector3d& qstar, const model2& m,
                          double dt) {
  const Eigen::Vector3d v = rates(m, 1), y1 = dofs(m, 1) - qstar, y0 = y1 - dt * v;
  return 0.5 * v.dot(bb.mass().asDiagonal() * v) + 0.5 * y0.dot(bb.stiffness() * y1);
}

/// The static solution q* = K^-1 F of the block under the gravity of a table tilted by beta.
Eigen::Vector3d equilibrium(const bed_block& bb, double beta) {
  const double w = rho * g * bb.b * bb.h;
  return bb.stiffness().ldlt().solve(Eigen::Vector3d(w * std::sin(beta), -w * std::cos(beta), 0));
}

} // namespace

TEST_CASE("a block with no contact falls freely: failed, no NaN", "[hard]") {
  one_thread single;
  // A free block 10 m above a fixed one: no springs, so no stable-step limit (relax takes its
  // free-flight step of 1e-3 s). Energy: leapfrog free fall loses 1/2 m g^2 dt^2 per step, so
  // the total must not rise at all (the bound's delta is 0 without springs).
  model2 m({rect(0, 0, 1, 1), rect(0, 11, 1, 12)}, {joint(30)}, rho);
  m.fix(0);
  REQUIRE(m.num_contacts() == 0);
  REQUIRE(std::isinf(m.stable_time_step(1.0)));
  local_stepper st;
  const auto r = relax_checked(st, m);
  REQUIRE(r.verdict == verdict::failed);
  CHECK(r.dt == 1e-3);
  CHECK(m.displacement(1).y() < -0.1); // fell past the failure distance (10 % of 1 m)
  CHECK(r.moving_blocks == std::vector<int>{1});
}

TEST_CASE("the energy check catches a rise once the motion has settled", "[hard]") {
  // The bound is no blanket: on a settled trace (kinetic energy ~0) a rise of 1e-6 of the
  // strain energy is flagged, while the same trace without it passes; and a rise while the
  // kinetic energy is large (within 3 omega dt sqrt(S K)) is allowed.
  energy_trace t;
  t.total = {0.0, -1.0, -1.0, -1.0};
  t.kinetic = {0.0, 1e-3, 0.0, 0.0};
  t.strain = {0.0, 1.0, 1.0, 1.0};
  CHECK(energy_excess(t, 1.6, 1e-12) <= 0.0);
  t.total[3] = -1.0 + 1e-6;
  CHECK(energy_excess(t, 1.6, 1e-12) > 0.0);
  t.total = {0.0, -1.0, -0.95, -1.0};
  t.kinetic = {0.0, 1e-2, 1e-2, 0.0};
  // S = 1 J of strain + 1 J of range: delta = 3 1.6 sqrt(2 1e-2) = 0.68 J per sample.
  CHECK(energy_excess(t, 1.6, 1e-12) <= 0.0);
}

TEST_CASE("every contact of a block breaks in the same step", "[hard]") {
  one_thread single;
  // A block bonded into a socket: fixed ceiling above, fixed walls left and right, bonds of
  // 500 Pa (cohesion and tension) that cannot carry its 26 kN per metre. Brittle law (a slip
  // breaks the bond too). Step 1 computes forces at rest and lets the block drop by
  // g dt^2 = 4e-6 m (dt = 6.4e-4 s); step 2 sees that drop everywhere at once: 4 kPa of tension
  // at the ceiling (kn 1e9) and 1.6 kPa of shear on the walls (ks 0.4e9), so every lump point of
  // every contact breaks in that one step. Then the block falls freely.
  const fdem::joint_material bond = joint(30, 1e9, 0.4e9, 500, 500);
  model2 m({rect(0, 0, 1, 1), rect(0, 1, 1, 2), rect(-1, 0, 0, 1), rect(1, 0, 2, 1)}, {bond}, rho);
  for (int b : {1, 2, 3})
    m.fix(b);
  REQUIRE(m.num_contacts() == 3);
  fdem::dynamic_relaxation<fdem::brittle_mohr_coulomb_law, fdem::local_damping> st;
  const double dt = 0.8 * m.stable_time_step(1.0);
  REQUIRE(dt > 5e-4);
  const std::size_t all_points = 3 * 2;
  // The energy through the breakage, sampled at every step: breaking releases the bonds'
  // strain energy (a sink), so the bound of hard_support.hpp holds across it.
  energy_trace trace;
  trace.record(m);
  st.do_steps(m, dt, 1);
  trace.record(m);
  CHECK(m.broken_points().empty());
  st.do_steps(m, dt, 1);
  trace.record(m);
  CHECK(m.broken_points().size() == all_points);
  require_finite_state(m);
  // Broken and open (ceiling) or broken and sliding without normal load (walls): no force, up
  // to the rounding of the symmetric block's rotation (it stays ~1e-20 rad, not exactly 0):
  // 1e-6 N against the ~1e5 N the bonds carried at breakage.
  st.do_steps(m, dt, 1);
  const auto h = m.hot_view();
  for (int c = 0; c < m.num_contacts(); ++c)
    for (int d = 0; d < 2; ++d)
      CHECK(std::abs(h.out_f[2 * c + d]) < 1e-6);
  trace.record(m);
  require_energy_non_increasing(trace, omega_dt(m, dt));
  m.begin_stage();
  const auto r = relax_checked(st, m);
  REQUIRE(r.verdict == verdict::failed);
  CHECK(m.displacement(0).y() < -0.1);
}

TEST_CASE("removing 90 % of a model in one stage", "[hard]") {
  // A 10 x 10 lattice of 1 m blocks on a fixed base, relaxed under gravity. Run with the default
  // thread count (unlike the tiny models): removal rebuilds the lists the threads share out.
  const int n = 10;
  std::vector<shape2> s{rect(0, -1, n, 0)};
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < n; ++i)
      s.push_back(rect(i, k, i + 1, k + 1));
  model2 m(s, {joint(30)}, rho);
  m.fix(0);
  local_stepper st;
  REQUIRE(relax_checked(st, m).verdict == verdict::stable);
  const auto loaded = m.save();
  const double w = rho * g;

  SECTION("remove the top nine rows: the bottom row springs back and stands") {
    std::vector<int> top;
    for (int b = 1 + n; b <= n * n; ++b)
      top.push_back(b);
    const Eigen::Vector2d parked = m.displacement(n * n);
    m.remove(top);
    REQUIRE(m.num_free_blocks() == n);
    REQUIRE(m.num_active_contacts() == n + (n - 1)); // to the base, and side by side
    m.begin_stage();
    const auto r = relax_checked(st, m);
    REQUIRE(r.verdict == verdict::stable);
    // The bottom row now carries only itself: u_z = -W / kn (1e-4: relax's tolerance, as in
    // part 1), down from -10 W / kn under the full column.
    for (int b = 1; b <= n; ++b)
      CHECK(m.displacement(b).y() == Approx(-w / 1e9).epsilon(1e-4));
    // Removed blocks are out of every loop: exactly where they were left.
    CHECK(m.displacement(n * n) == parked);
    // And the removal is undone by restore().
    m.restore(loaded);
    CHECK(m.num_free_blocks() == n * n);
    m.begin_stage();
    CHECK(relax_checked(st, m).verdict == verdict::stable);
  }
  SECTION("remove the bottom nine rows: the top row is left in the air and falls") {
    std::vector<int> bottom;
    for (int b = 1; b <= n * (n - 1); ++b)
      bottom.push_back(b);
    m.remove(bottom);
    REQUIRE(m.num_free_blocks() == n);
    m.begin_stage();
    const auto r = relax_checked(st, m);
    REQUIRE(r.verdict == verdict::failed);
    CHECK(r.moving_blocks.size() == static_cast<std::size_t>(n));
  }
}

TEST_CASE("rotation-dominated failure: a 1 x 4 block topples at tan(beta) = b/h", "[hard]") {
  one_thread single;
  // phi = 40 deg, so it could only slide past 40 deg; the corner rule topples it at
  // atan(1/4) = 14.04 deg. 13.5 deg stands, 14.6 deg topples about its down-slope corner.
  const double b = 1.0, h = 4.0;
  for (double beta_deg : {13.5, 14.6}) {
    INFO("beta = " << beta_deg << " deg");
    model2 m = block_on_base(b, h, joint(40), deg(beta_deg));
    local_stepper st;
    const auto r = relax_checked(st, m);
    if (beta_deg < 14.04) {
      REQUIRE(r.verdict == verdict::stable);
      continue;
    }
    REQUIRE(r.verdict == verdict::failed);
    // Rotation-dominated: the down-slope bottom corner (the pivot, at (b, 0)) has barely moved
    // while the centroid has moved the failure distance; the block tips toward +y.
    const Eigen::Vector2d pivot = m.point_displacement(1, Eigen::Vector2d(b, 0.0));
    const double centroid = m.displacement(1).norm();
    CHECK(centroid > 0.1);
    CHECK(pivot.norm() < 0.1 * centroid);
    CHECK(m.rotation(1)(0) < 0.0);
    // The centroid's motion is the rotation about the pivot: |theta| times the 2.06 m lever.
    CHECK(std::abs(m.rotation(1)(0)) * std::hypot(b / 2, h / 2) == Approx(centroid).epsilon(0.1));
  }
}

TEST_CASE("an undamped run of 1e6 steps conserves the leapfrog invariant", "[hard]") {
  // One 1 x 0.5 block on its bed, linear springs, no damping, released from rest under a 20 deg
  // tilted gravity, which sets all three DOFs oscillating about q* (q* has a shear, a normal
  // and a rotation part): a 3-DOF linear system. (Released from rest, not kicked: the
  // incremental shear would read a kick v_{-1/2} as a shear of dt v already in the spring.) The
  // leapfrog conserves H = 1/2 v^T M v + 1/2 y_n^T K y_{n+1} exactly in exact arithmetic; in
  // double, rounding adds a random walk of ~sqrt(1e6) 1e-16 and at most a systematic 1e6 1e-16 =
  // 1e-10: the drift bound is 1e-9 relative over the 1e6 steps. energy() itself is staggered
  // (hard_support.hpp): it must stay within 3 omega dt sqrt(U K) of H (plus the constant that
  // relates absolute and equilibrium-relative potential).
  one_thread single;
  const bed_block bb{1.0, 0.5, 1e9, 0.4e9};
  const double beta = deg(20);
  model2 m = block_on_base(bb.b, bb.h, joint(30, bb.kn, bb.ks), beta);
  const Eigen::Vector3d qstar = equilibrium(bb, beta);
  const double dt = 0.8 * m.stable_time_step(1.0);
  const double wdt = bb.omega_max() * dt;
  fdem::dynamic_relaxation<fdem::linear_elastic_law, fdem::no_damping> st;
  st.do_steps(m, dt, 1);
  const double h0 = leapfrog_invariant(bb, qstar, m, dt);
  // energy() counts strain from unstretched springs and gravity from the start:
  // U(q) - F.q = 1/2 y^T K y - 1/2 q*^T K q*.
  const double offset = -0.5 * qstar.dot(bb.stiffness() * qstar);
  const long steps = 1000000, every = 1000;
  double drift = 0.0, worst_mismatch = 0.0;
  for (long s = 0; s < steps; s += every) {
    st.do_steps(m, dt, every);
    const double hk = leapfrog_invariant(bb, qstar, m, dt);
    drift = std::max(drift, std::abs(hk - h0));
    const auto e = m.energy();
    const double bound = 3.0 * wdt * std::sqrt((e.strain + h0) * e.kinetic) + 1e-12 * h0;
    worst_mismatch = std::max(worst_mismatch, std::abs(e.total() - offset - hk) / bound);
  }
  require_finite_state(m);
  INFO("H0 = " << h0 << " J, drift " << drift << " J, energy() mismatch / bound "
               << worst_mismatch);
  if (std::getenv("FDEM_HARD_REPORT"))
    std::printf("undamped 1e6 steps: H0 %.6g J, drift %.3g J (%.3g of H0), energy() mismatch "
                "%.3g of its bound\n",
                h0, drift, drift / h0, worst_mismatch);
  CHECK(drift <= 1e-9 * h0);
  CHECK(worst_mismatch <= 1.0);
}

TEST_CASE("the time step: 0.99 of the limit is stable, above it is refused, and why", "[hard]") {
  one_thread single;
  const bed_block bb{1.0, 0.5, 1e9, 0.4e9};
  model2 m = block_on_base(bb.b, bb.h, joint(30, bb.kn, bb.ks), deg(10));
  const double limit = m.stable_time_step(1.0); // 2 / omega_max from the Gershgorin-type bound
  const double true_limit = 2.0 / bb.omega_max();
  // The bound is an upper bound of the highest frequency: the library's limit is safe.
  REQUIRE(limit <= true_limit);

  SECTION("relax at 0.99 of the limit converges") {
    local_stepper st;
    fdem::relax_options opt;
    opt.time_step = 0.99 * limit;
    const auto r = relax_checked(st, m, opt);
    REQUIRE(r.verdict == verdict::stable);
    CHECK(r.dt == opt.time_step);
  }
  SECTION("undamped at 0.99 of the true limit (omega dt = 1.98): bounded for 1e5 steps") {
    const Eigen::Vector3d qstar = equilibrium(bb, deg(10));
    const double dt = 0.99 * true_limit;
    fdem::dynamic_relaxation<fdem::linear_elastic_law, fdem::no_damping> st;
    st.do_steps(m, dt, 1);
    const double h0 = leapfrog_invariant(bb, qstar, m, dt);
    const double a0 = qstar.norm(); // released from rest at q = 0
    double amp = 0.0;
    for (int k = 0; k < 100; ++k) {
      st.do_steps(m, dt, 1000);
      amp = std::max(amp, (dofs(m, 1) - qstar).norm());
      // Same rounding argument as the 1e6-step run (here 1e5 steps).
      CHECK(std::abs(leapfrog_invariant(bb, qstar, m, dt) - h0) <= 1e-9 * h0);
    }
    // Bounded: near omega dt = 2 the leapfrog's amplitude swells by 1/sqrt(1 - (omega dt/2)^2)
    // = 7.1 at most (and the modes mix it); 100x would be growth.
    CHECK(amp < 100 * a0);
    require_finite_state(m);
  }
  SECTION("a requested step above the limit is refused, naming the step and the limit") {
    local_stepper st;
    fdem::relax_options opt;
    opt.time_step = 1.01 * limit;
    std::ostringstream lim;
    lim.precision(17);
    lim << limit;
    REQUIRE_THROWS_AS(fdem::relax(st, m, opt), fdem::invalid_parameter);
    REQUIRE_THROWS_WITH(fdem::relax(st, m, opt),
                        Catch::Contains("relax_options.time_step") && Catch::Contains(lim.str()));
    CHECK(m.steps() == 0); // refused before a single step
  }
  SECTION("why the refusal matters: 1.5x the true limit, forced through do_steps, blows up") {
    // omega dt = 3: the leapfrog's growth factor is |(2 - 9 - sqrt(45)) / 2| = 6.85 per step.
    // Detected as the distance from equilibrium growing 1e6-fold, long before any overflow.
    const Eigen::Vector3d qstar = equilibrium(bb, deg(10));
    fdem::dynamic_relaxation<fdem::linear_elastic_law, fdem::no_damping> st;
    const double dt = 1.5 * true_limit;
    const double a0 = qstar.norm(); // released from rest at q = 0
    long detected = -1;
    for (long s = 1; s <= 200 && detected < 0; ++s) {
      st.do_steps(m, dt, 1);
      if ((dofs(m, 1) - qstar).norm() > 1e6 * a0) detected = s;
    }
    INFO("growth detected after " << detected << " steps");
    CHECK(detected > 0);
    CHECK(detected <= 50);   // 6.85^8 = 5e6: within a few tens of steps
    require_finite_state(m); // stopped at detection: still finite, nothing silently NaN
  }
}

TEST_CASE("float and double agree to float precision on a small relaxation", "[hard]") {
  one_thread single;
  // Two blocks stacked on a base, 10 deg tilt, plane strain and 3D, in float and in double.
  // Both runs stop once the unbalanced force is below 1e-5 of the weight, so each is within a
  // ~1e-5 relative band of the exact equilibrium; float's own rounding (6e-8 relative on
  // O(W) sums) is far below that. Agreement to 1e-4 of the largest displacement.
  const fdem::joint_material mat = joint(30);
  auto compare = [](auto& md, auto& mf) {
    md.fix(0);
    mf.fix(0);
    md.set_gravity(tilted(deg(10)));
    mf.set_gravity(tilted(deg(10)));
    local_stepper sd, sf;
    const auto rd = relax_checked(sd, md);
    const auto rf = relax_checked(sf, mf);
    REQUIRE(rd.verdict == verdict::stable);
    REQUIRE(rf.verdict == verdict::stable);
    double scale = 0.0, diff = 0.0;
    for (int b = 1; b < md.num_blocks(); ++b) {
      scale = std::max(scale, md.displacement(b).norm());
      diff = std::max(diff, (md.displacement(b) - mf.displacement(b)).norm());
      diff = std::max(diff, (md.rotation(b) - mf.rotation(b)).norm() * 0.5); // lever ~0.5 m
    }
    INFO("largest displacement " << scale << " m, largest difference " << diff << " m");
    CHECK(scale > 0.0);
    CHECK(diff <= 1e-4 * scale);
  };
  SECTION("plane strain") {
    const std::vector<shape2> s{rect(-2, -1, 3, 0), rect(0, 0, 1, 0.5), rect(0, 0.5, 1, 1.5)};
    model2 md(s, {mat}, rho);
    fdem::model<fdem::plane_strain, float> mf(s, {mat}, rho);
    compare(md, mf);
  }
  SECTION("3D") {
    using v3 = Eigen::Vector3d;
    const std::vector<shape3> s{box(v3(-1, -1, -1), v3(2, 2, 0)), box(v3(0, 0, 0), v3(1, 1, 0.5)),
                                box(v3(0, 0, 0.5), v3(1, 1, 1.5))};
    fdem::model<fdem::space_3d> md(s, {mat}, rho);
    fdem::model<fdem::space_3d, float> mf(s, {mat}, rho);
    compare(md, mf);
  }
}
