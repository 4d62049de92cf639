// A block on an incline (tilted gravity), plane strain and 3D:
// - the sliding threshold tan(beta) = tan(phi) + c A / (W cos beta) with relax() verdicts;
// - undamped sliding with c = 0: after the start-up the block slides with exactly
//   a = g (sin beta - cos beta tan phi), and the start-up itself (the shear springs' stick phase)
//   matches the closed form of an elastic-perfectly-plastic spring.
//
// About the start-up (the finding that s(t) = a t^2 / 2 is "1.8 % off" for a 1 x 1 block): a
// block at rest with unloaded shear springs first sticks: it oscillates on its shear spring
// (omega_s^2 = ks A / m) under F = m g sin(beta) until the spring force reaches
// Fmax = m g cos(beta) tan(phi), at cos(omega_s t1) = 1 - Fmax/F. It then slides at constant
// friction, keeping the velocity it gained over the rigid block for ever (Coulomb friction at
// constant normal force cannot take it back): s(t) = s0 + v0 t + a t^2/2 with
// v0 = (F/(m omega_s)) sin(omega_s t1) - a t1 <= g sin(beta)/omega_s. The relative error of
// s(T) against a T^2/2 is about 2 v0/(a T): a few mm/s of v0 is 1.8 % for beta = 22, phi = 20 deg
// (a = 0.36 m/s^2) over 1 s, and ten times more over 0.1 s. It is physics of the elastic contact,
// not a rocking transient: with the rotation held the offset is the same (it is the closed form
// above, 1.95 mm/s for 1 x 1 at beta = 30, phi = 20 deg); rocking adds 5-10 % to v0 through the
// shear-rocking coupling of the base; the corner and Gauss rules give the same v0; a time-step
// factor f = 0.8 resolves the stick phase in ~3 steps and adds ~15 % to v0 over f -> 0; a
// 1 x 0.25 slab has half the v0 because omega_s grows as 1/sqrt(m). Starting
// from zero normal force adds an undamped normal bounce (Fn swings between 0 and 2 W cos beta for
// ever) whose friction deficit (the shear springs must reload at each rise of Fn) raises v0 by
// 1.3-2.5x in these runs; so does settling under the full gravity and then tilting (the normal
// force drops from W to W cos beta at once). Settling under the normal component first removes
// it. A fit of the acceleration over the later half of the run is exact to round-off.
#include "core_scenes.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <vector>

using namespace core_scenes;

namespace {

template <class Space> std::vector<fdem::block_shape<Space>> block_scene(double b, double h) {
  if constexpr (Space::dim == 2)
    return block_on_base_2d(b, h);
  else
    return block_on_base_3d(b, h, 1.0);
}

template <class Space> unsigned all_rotations() {
  return Space::dim == 2 ? fdem::dof_rx : (fdem::dof_rx | fdem::dof_ry | fdem::dof_rz);
}

// Down-slope displacement of block 1 (gravity is tilted toward -y).
template <class Model> double slide(const Model& m) {
  return -m.displacement(1)(Model::D == 2 ? 0 : 1);
}

// The elastic-plastic start-up of a block of mass m on a shear spring k under down-slope force
// F (per unit mass f) and friction limit fmax (per unit mass): offset (s0, v0) of the sliding
// phase s = s0 + v0 t + a t^2/2.
struct startup {
  double s0, v0, v1; ///< offset of the sliding phase, and the velocity at the end of sticking
};
startup stick_phase(double f, double fmax, double omega) {
  const double a = f - fmax;
  const double t1 = std::acos(1.0 - fmax / f) / omega;
  const double v1 = f / omega * std::sin(omega * t1);
  const double x1 = f / (omega * omega) * (1.0 - std::cos(omega * t1));
  return {x1 - v1 * t1 + 0.5 * a * t1 * t1, v1 - a * t1, v1};
}

template <class Space> void check_threshold() {
  const serial_threads serial;
  // A 2 x 1 block (1 m deep in 3D), phi = 30 deg, c = 5 kPa, sigma_t = 5 kPa. Per metre:
  // W = rho g b h, A = b, and tan(beta) = tan(phi) + c A/(W cos beta) solves to
  // sin(beta - phi) = c A cos(phi) / W. The back lump point stays in compression at the
  // threshold (resultant inside the base), so tension plays no part.
  const double b = 2.0, h = 1.0, phi = 30 * pi / 180, c = 5e3;
  const double W = density * g * b * h, A = b;
  const double beta_star = phi + std::asin(c * A * std::cos(phi) / W);
  INFO(Space::name << ": threshold beta* = " << beta_star * 180 / pi << " deg");
  // Margins +/- 1 % in tan(beta). The threshold is exact for the model: the points of a rigid
  // block's base share one shear displacement, and a perfectly plastic point that reaches its
  // limit first keeps carrying it while the others load up, so all of them reach
  // Fn tan(phi) + c S together and the sum is W cos(beta) tan(phi) + c A. The margin only has to
  // beat what relax() resolves: below, a static state exists and the sudden tilt's overshoot
  // (local damping lets a suddenly loaded spring overshoot by 1/3) costs at most micrometres of
  // plastic slip against the 0.1 m failure distance; above, 1 % of tan(beta) leaves ~1 % of W
  // unbalanced, which moves the block 0.1 m in ~4 s of model time (~2e4 steps, budget 2e5).
  for (const double factor : {0.99, 1.01}) {
    const double beta = std::atan(factor * std::tan(beta_star));
    fdem::model<Space> m(block_scene<Space>(b, h), {joint(phi, c, c)}, density);
    m.fix(0);
    m.set_gravity(tilted_gravity(beta));
    fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
    const auto r = fdem::relax(st, m);
    INFO("tan(beta) = " << factor << " tan(beta*): " << fdem::to_string(r.verdict) << " after "
                        << r.steps << " steps (" << r.reason << "), ratio " << r.ratio);
    if (factor < 1) {
      CHECK(r.verdict == fdem::verdict::stable);
      CHECK(r.max_displacement < 1e-4);
    } else {
      CHECK(r.verdict == fdem::verdict::failed);
      CHECK(!r.diverged);
      REQUIRE(r.moving_blocks.size() == 1);
      CHECK(r.moving_blocks[0] == 1);
      // Sliding, not toppling: every lump point of the base slips.
      CHECK(r.slipping_points.size() == static_cast<std::size_t>(Space::points));
      // Failed by distance (0.1 m) or by kinetic energy rising while out of balance; either
      // way the block is on its way down the slope.
      CHECK(slide(m) > 0.0);
      CHECK(-m.velocity(1)(Space::dim == 2 ? 0 : 1) > 0.0);
    }
  }
}

// Undamped sliding of a block b x h, c = 0, settled first under the normal component of the
// tilted gravity (no normal bounce), then tilted at once. Returns nothing; checks inside.
template <class Space> void check_sliding(double b, double h, bool hold_rotation) {
  const serial_threads serial;
  const double beta = 30 * pi / 180, phi = 20 * pi / 180;
  const double a = g * (std::sin(beta) - std::cos(beta) * std::tan(phi));
  fdem::model<Space> m(block_scene<Space>(b, h), {joint(phi, 0.0, 0.0)}, density);
  m.fix(0);
  if (hold_rotation) m.constrain(1, all_rotations<Space>());
  m.set_gravity(Eigen::Vector3d(0, 0, -g * std::cos(beta)));
  {
    fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> settle;
    fdem::relax_options o;
    o.tolerance = 1e-10;
    REQUIRE(fdem::relax(settle, m, o).verdict == fdem::verdict::stable);
  }
  m.set_velocity(1, Eigen::Matrix<double, Space::dim, 1>::Zero());
  m.set_angular_velocity(1, Eigen::Matrix<double, Space::rot, 1>::Zero());
  m.set_gravity(tilted_gravity(beta));
  const double s_start = slide(m);
  // f = 0.2: the stick phase lasts ~12 steps instead of ~3 at f = 0.8 (see the tolerance below).
  const double dt = m.stable_time_step(0.2);
  const double T = 1.0;
  const long n = static_cast<long>(std::ceil(T / dt));
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::no_damping> st;
  std::vector<double> ts, ss;
  for (long i = 1; i <= n; ++i) {
    st.do_step(m, dt);
    if (i > n / 2) {
      ts.push_back(static_cast<double>(i) * dt);
      ss.push_back(slide(m) - s_start);
    }
  }
  const double t_end = static_cast<double>(n) * dt, s_end = slide(m) - s_start;
  // Least-squares s = s0 + v0 t + a t^2/2 over the later half.
  Eigen::MatrixXd X(static_cast<Eigen::Index>(ts.size()), 3);
  Eigen::VectorXd y(static_cast<Eigen::Index>(ts.size()));
  for (std::size_t i = 0; i < ts.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    X(r, 0) = 1.0;
    X(r, 1) = ts[i];
    X(r, 2) = 0.5 * ts[i] * ts[i];
    y(r) = ss[i];
  }
  const Eigen::Vector3d fit = X.colPivHouseholderQr().solve(y);
  const double mass = density * b * h, omega_s = std::sqrt(4e9 * b / mass);
  const startup su = stick_phase(g * std::sin(beta), g * std::cos(beta) * std::tan(phi), omega_s);
  INFO(Space::name << " block " << b << " x " << h << (hold_rotation ? ", rotation held" : "")
                   << ": a_fit = " << fit(2) << " vs a = " << a << "; v0 = " << fit(1)
                   << " (elastic-plastic 1-DOF closed form " << su.v0 << ", bound "
                   << g * std::sin(beta) / omega_s
                   << "); s(T)/(a T^2/2) - 1 = " << s_end / (0.5 * a * t_end * t_end) - 1);
  // Once every point slips, friction is tan(phi) sum Fn = tan(phi) W cos(beta) exactly (rocking
  // moves normal force between the points, never changes the sum: the rocking mode of a
  // symmetric block carries no net normal force), so the force is constant and leapfrog
  // integrates a constant force exactly. 1e-9 relative: the settle leaves sum Fn off by its
  // tolerance (1e-10 of W); measured ~1e-13.
  CHECK(fit(2) == Approx(a).epsilon(1e-9));
  // Leapfrog starting from v(-dt/2) = 0 puts u_n at the continuous time t_n + dt/2.
  const double te = t_end + 0.5 * dt;
  if (hold_rotation) {
    // Pure translation: the stick phase is the 1-DOF elastic-plastic closed form. Tolerance:
    // the discrete stick phase ends within a step of the exact t1, where the capped spring
    // force differs by at most k v1 dt, i.e. a velocity error (omega_s dt)^2 v1 = 1.7 % of v0 at
    // f = 0.2; measured 0.1 %.
    const double tol = (omega_s * dt) * (omega_s * dt) * su.v1 * te;
    CHECK(std::abs(s_end - (su.s0 + su.v0 * te + 0.5 * a * te * te)) <= tol);
  } else {
    // With rocking the offset is not a closed form; it must be a gain (v0 > 0) below the 1-DOF
    // bound g sin(beta)/omega_s (the largest velocity the shear spring's oscillation can give).
    const double excess = s_end - 0.5 * a * te * te;
    CHECK(excess > 0);
    CHECK(excess < g * std::sin(beta) / omega_s * te);
  }
}

} // namespace

TEST_CASE("block on an incline: sliding threshold with cohesion and friction", "[incline]") {
  SECTION("plane strain") { check_threshold<fdem::plane_strain>(); }
  SECTION("3D") { check_threshold<fdem::space_3d>(); }
}

TEST_CASE("block on an incline: undamped sliding s = g (sin b - cos b tan phi) t^2 / 2",
          "[incline]") {
  SECTION("plane strain 1 x 1") { check_sliding<fdem::plane_strain>(1.0, 1.0, false); }
  SECTION("plane strain 1 x 0.25 slab") { check_sliding<fdem::plane_strain>(1.0, 0.25, false); }
  SECTION("plane strain 1 x 1, rotation held") {
    check_sliding<fdem::plane_strain>(1.0, 1.0, true);
  }
  SECTION("3D 1 x 1") { check_sliding<fdem::space_3d>(1.0, 1.0, false); }
  SECTION("3D 1 x 1, rotations held") { check_sliding<fdem::space_3d>(1.0, 1.0, true); }
}
