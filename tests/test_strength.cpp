// Strength of a lump point (docs/MODEL.md sect. 4):
// - tension cut-off: a block hanging from a fixed one detaches exactly when its weight exceeds
//   sigma_t A, and a detached point never regains tensile strength (it carries compression again
//   once pushed back, nothing in tension);
// - Coulomb slip, residual policy: with keep_cohesion a block loaded past its peak and unloaded
//   holds again with c; with drop_cohesion (brittle) the first slip takes c away, so the block
//   cannot hold at an angle it held before, while friction alone still holds below phi.
#include "core_scenes.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace core_scenes;

namespace {

template <class Space> using vec_t = typename fdem::model<Space>::vec;

// Block 0 fixed above, block 1 (b x h, 1 m deep in 3D) hanging under it: the contact normal
// runs from 0 to 1, downward, so gravity opens it.
template <class Space> std::vector<fdem::block_shape<Space>> hanging(double b, double h) {
  if constexpr (Space::dim == 2)
    return {rect(-b, 0.0, b, 1.0), rect(-b / 2, -h, b / 2, 0.0)};
  else
    return {box(vec3(-1, -b, 0.0), vec3(1, b, 1.0)),
            box(vec3(-0.5, -b / 2, -h), vec3(0.5, b / 2, 0.0))};
}

template <class Space> double z_of(const vec_t<Space>& v) { return v(Space::dim - 1); }

// The hanging block's weight over sigma_t A at `density_factor` of the critical density.
template <class Space> void check_cut_off() {
  const serial_threads serial;
  const double b = 1.0, h = 0.8, sigma_t = 20e3;
  // W = rho g b h (per metre / 1 m deep), A = b: detachment at rho* = sigma_t / (g h).
  const double rho_star = sigma_t / (g * h);
  const auto mat = joint(30 * pi / 180, 50e3, sigma_t);
  // The gravity is applied at once, so the damping must not let the spring overshoot the static
  // tension: the hanging block's normal mode is a single degree of freedom (the load is
  // symmetric, nothing rocks), and mass-proportional viscous damping at 1.5x critical for it
  // approaches the static state monotonically. The static tension per lump point is exactly
  // W/A of its share S, so the margins (+/- 1 % in density) only have to beat relax()'s
  // tolerance (1e-5 of W): stable below, and above the points break at the first pull.
  for (const double factor : {0.99, 1.01}) {
    const double rho = factor * rho_star;
    fdem::model<Space> m(hanging<Space>(b, h), {mat}, rho);
    m.fix(0);
    const double omega = std::sqrt(mat.normal_stiffness * b / (rho * b * h));
    fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::viscous_damping> st(
        {}, fdem::viscous_damping::for_mode(omega, 1.5));
    // 2e4 steps are ~40 decay times of the overdamped mode (rate omega (1.5 - sqrt(1.25)) ~
    // 0.38 omega, ~7 steps per 1/omega): the static state is reached, or the points broke.
    fdem::relax_options load;
    load.max_steps = 20000;
    const auto r = fdem::relax(st, m, load);
    INFO(Space::name << ": weight / (sigma_t A) = " << factor << " -> "
                     << fdem::to_string(r.verdict) << " after " << r.steps << " steps (" << r.reason
                     << "), " << m.broken_points().size() << " points broken");
    // Then the same with local damping, which lets a detached block fall (the viscous damping,
    // mass-proportional, would hold it to a drift of g / c ~ 2 mm/s).
    fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> fall;
    const auto r2 = fdem::relax(fall, m);
    if (factor < 1) {
      CHECK(r.verdict == fdem::verdict::stable);
      CHECK(r2.verdict == fdem::verdict::stable);
      CHECK(m.broken_points().empty());
      // Opening W/(kn A) at every point, the block hanging by its springs.
      for (int k = 0; k < Space::points; ++k)
        CHECK(m.normal_opening(0, k) ==
              Approx(rho * g * b * h / (mat.normal_stiffness * b)).epsilon(1e-4));
    } else {
      CHECK(m.broken_points().size() == static_cast<std::size_t>(Space::points));
      CHECK(r2.verdict == fdem::verdict::failed);
      CHECK(z_of<Space>(m.displacement(1)) < -0.05);
    }
  }
}

// After detaching: pushed back it carries compression; pulled again it falls with no tension.
template <class Space> void check_no_regain() {
  const serial_threads serial;
  const double b = 1.0, h = 0.8, sigma_t = 20e3;
  const double rho = 1.2 * sigma_t / (g * h); // 20 % over the cut-off: it detaches
  const auto mat = joint(30 * pi / 180, 50e3, sigma_t);
  fdem::model<Space> m(hanging<Space>(b, h), {mat}, rho);
  m.fix(0);
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
  REQUIRE(fdem::relax(st, m).verdict == fdem::verdict::failed);
  REQUIRE(m.broken_points().size() == static_cast<std::size_t>(Space::points));

  // Reverse gravity: the block comes back up and rests against block 0 in compression.
  m.begin_stage();
  m.set_gravity(Eigen::Vector3d(0, 0, g));
  fdem::relax_options back;
  back.failure_distance = 10.0; // it has to travel back the ~0.1 m it fell
  back.max_steps = 1000000;
  const auto r_back = fdem::relax(st, m, back);
  INFO("pushed back: " << fdem::to_string(r_back.verdict) << " (" << r_back.reason << ")");
  REQUIRE(r_back.verdict == fdem::verdict::stable);
  for (int k = 0; k < Space::points; ++k) {
    // Closed by W/(kn A) (compression), and still broken.
    CHECK(m.normal_opening(0, k) ==
          Approx(-rho * g * b * h / (mat.normal_stiffness * b)).epsilon(1e-3));
    CHECK((m.point_flags(0, k) & fdem::point_broken) != 0);
  }

  // Pull again with a tenth of the weight it once held (0.12 sigma_t A): it falls.
  m.begin_stage();
  m.set_gravity(Eigen::Vector3d(0, 0, -0.1 * g));
  const auto r_pull = fdem::relax(st, m);
  INFO("pulled again at 0.12 sigma_t A: " << fdem::to_string(r_pull.verdict) << " ("
                                          << r_pull.reason << ")");
  CHECK(r_pull.verdict == fdem::verdict::failed);
  CHECK(z_of<Space>(m.stage_displacement(1)) < -0.05);
  // The same pull on an intact bond holds.
  fdem::model<Space> fresh(hanging<Space>(b, h), {mat}, rho);
  fresh.fix(0);
  fresh.set_gravity(Eigen::Vector3d(0, 0, -0.1 * g));
  CHECK(fdem::relax(st, fresh).verdict == fdem::verdict::stable);
}

// Tilts the table from its current angle to `beta` in 1 deg steps, relaxing each; returns the
// last verdict. Small steps keep the shear springs' overshoot (1/3 of a suddenly applied load
// under local damping) to a third of one step's increment.
template <class Model, class Stepper>
fdem::verdict tilt_to(Model& m, Stepper& st, double from, double beta) {
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(beta - from) / (pi / 180))));
  fdem::verdict v = fdem::verdict::stable;
  for (int i = 1; i <= n && v == fdem::verdict::stable; ++i) {
    m.set_gravity(tilted_gravity(from + (beta - from) * i / n));
    v = fdem::relax(st, m).verdict;
  }
  return v;
}

template <class Space> std::vector<fdem::block_shape<Space>> slab(double b, double h) {
  if constexpr (Space::dim == 2)
    return block_on_base_2d(b, h);
  else
    return block_on_base_3d(b, h, 1.0);
}

// A 2 x 1 block, phi = 20 deg, c A = W / 2 (threshold: sin(beta - phi) = cos(phi) / 2,
// beta* = 48.0 deg). Holds at 25 deg, slips at 60 deg; back to 25 deg it holds again only if it
// kept c (tan 25 > tan 20: friction alone cannot hold it).
template <class Space, class Law> void check_residual(bool keeps) {
  const serial_threads serial;
  constexpr int D = Space::dim;
  const double b = 2.0, h = 1.0, phi = 20 * pi / 180;
  const double W = density * g * b * h, c = 0.5 * W / b;
  const double beta1 = 25 * pi / 180, beta2 = 60 * pi / 180;
  fdem::model<Space> m(slab<Space>(b, h), {joint(phi, c, c)}, density);
  m.fix(0);
  fdem::dynamic_relaxation<Law, fdem::local_damping> st;
  m.set_gravity(tilted_gravity(0));
  REQUIRE(fdem::relax(st, m).verdict == fdem::verdict::stable);
  REQUIRE(tilt_to(m, st, 0.0, beta1) == fdem::verdict::stable);
  REQUIRE(m.broken_points().empty());

  // Past the peak: slip about 2 mm at 60 deg.
  m.begin_stage();
  m.set_gravity(tilted_gravity(beta2));
  long steps = 0;
  const double dt = m.stable_time_step(0.8);
  while (-m.stage_displacement(1)(D == 2 ? 0 : 1) < 2e-3 && steps < 200000) {
    st.do_steps(m, dt, 100);
    steps += 100;
  }
  REQUIRE(-m.stage_displacement(1)(D == 2 ? 0 : 1) >= 2e-3);
  INFO(Space::name << (keeps ? ", keep cohesion" : ", drop cohesion")
                   << ": slipped 2 mm at 60 deg in " << steps << " steps");
  CHECK(m.slipping_points().size() == static_cast<std::size_t>(Space::points));

  // Unload to the angle it held before.
  m.begin_stage();
  m.set_gravity(tilted_gravity(beta1));
  const auto r = fdem::relax(st, m);
  INFO("back at 25 deg: " << fdem::to_string(r.verdict) << " (" << r.reason << ")");
  if (keeps) {
    CHECK(r.verdict == fdem::verdict::stable);
    CHECK(m.broken_points().empty());
  } else {
    CHECK(r.verdict == fdem::verdict::failed);
    CHECK(m.broken_points().size() == static_cast<std::size_t>(Space::points));
    // Friction alone still holds it below phi.
    m.begin_stage();
    m.set_velocity(1, vec_t<Space>::Zero());
    m.set_angular_velocity(1, Eigen::Matrix<double, Space::rot, 1>::Zero());
    m.set_gravity(tilted_gravity(15 * pi / 180));
    CHECK(fdem::relax(st, m).verdict == fdem::verdict::stable);
  }
}

} // namespace

TEST_CASE("tension cut-off: a hanging block detaches when W > sigma_t A", "[strength]") {
  SECTION("plane strain") { check_cut_off<fdem::plane_strain>(); }
  SECTION("3D") { check_cut_off<fdem::space_3d>(); }
}

TEST_CASE("tension cut-off: a detached point never regains tensile strength", "[strength]") {
  SECTION("plane strain") { check_no_regain<fdem::plane_strain>(); }
  SECTION("3D") { check_no_regain<fdem::space_3d>(); }
}

TEST_CASE("Coulomb slip: keep_cohesion holds again after slip, drop_cohesion does not",
          "[strength]") {
  SECTION("plane strain, keep") {
    check_residual<fdem::plane_strain, fdem::mohr_coulomb_law>(true);
  }
  SECTION("plane strain, drop") {
    check_residual<fdem::plane_strain, fdem::brittle_mohr_coulomb_law>(false);
  }
  SECTION("3D, keep") { check_residual<fdem::space_3d, fdem::mohr_coulomb_law>(true); }
  SECTION("3D, drop") { check_residual<fdem::space_3d, fdem::brittle_mohr_coulomb_law>(false); }
}
