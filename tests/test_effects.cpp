// Effects on the blocks (pseudo-static earthquake, surcharge, joint water) against closed forms:
// a rigid block on a plane with water uplift and kh (and kv) by strength reduction, Hoek & Bray's
// planar wedge with a water-filled tension crack, a surcharge on a block, the buoyancy of a
// submerged block, the tension cut-off on effective stress, bitwise determinism across threads
// with effects on, the loads in the saved state, the law's point context, and bad input refused
// by name.
#include "core_scenes.hpp"

#include "fdem/effects/apply_effects.hpp"
#include "fdem/effects/joint_water.hpp"
#include "fdem/effects/pseudo_static.hpp"
#include "fdem/effects/surcharge.hpp"
#include "fdem/io/checkpoint_file.hpp"
#include "fdem/stability/factor_of_safety.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace core_scenes;
using Catch::Matchers::Contains;

namespace {

using stepper = fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping>;
constexpr double gamma_w = 9810.0;

/// The rectangle [s0, s1] x [t0, t1] of the frame (d, n) = ((cos psi, sin psi), (-sin psi, cos
/// psi)): a block on a plane through the origin that rises at psi toward +y.
shape2 plane_rect(double s0, double t0, double s1, double t1, double psi, int tag = 0) {
  const vec2 d(std::cos(psi), std::sin(psi)), n(-std::sin(psi), std::cos(psi));
  auto at = [&](double s, double t) { return vec2(s * d + t * n); };
  return {{at(s0, t0), at(s1, t0), at(s1, t1), at(s0, t1)}, {tag, tag, tag, tag}};
}

// A 2 x 1 m block on a plane at psi 30 deg (a fixed base, block 0), phi 40 deg, c 10 kPa, its
// base centred on the origin.
constexpr double pl_b = 2.0, pl_h = 1.0, pl_psi = 30 * pi / 180, pl_phi = 40 * pi / 180,
                 pl_c = 10e3;

fdem::model<fdem::plane_strain> block_on_plane() {
  fdem::model<fdem::plane_strain> m(
      {plane_rect(-6, -2, 6, 0, pl_psi), plane_rect(-pl_b / 2, 0, pl_b / 2, pl_h, pl_psi)},
      {joint(pl_phi, pl_c, pl_c)}, density);
  m.fix(0);
  return m;
}

} // namespace

namespace {

/// Hoek & Bray's rigid block on a plane at psi under weight W, uplift U on its base, a
/// pseudo-static kh W (out of the face, down the dip's direction) and kv W (up):
///   F = (c A + (W' cos psi - U - kh W sin psi) tan phi) / (W' sin psi + kh W cos psi),
/// W' = (1 - kv) W. With kv = 0 it is the closed form.
double plane_closed_form(double W, double A, double U, double kh, double kv) {
  const double Wv = (1 - kv) * W;
  return (pl_c * A + (Wv * std::cos(pl_psi) - U - kh * W * std::sin(pl_psi)) * std::tan(pl_phi)) /
         (Wv * std::sin(pl_psi) + kh * W * std::cos(pl_psi));
}

/// Strength reduction from the loaded state: relaxed, then F with the tolerance `tol`.
template <class Model> fdem::fos_result fos_of(Model& m, double tol = 0.004) {
  stepper st;
  fdem::relax_options ro;
  const auto eq = fdem::relax(st, m, ro);
  INFO("equilibrium: " << eq.reason);
  fdem::fos_options o;
  o.tolerance = tol;
  o.relax = ro;
  return fdem::factor_of_safety(m, st, m.save(), o);
}

} // namespace

TEST_CASE("block on a plane: uplift U and kh, kv by strength reduction against Hoek & Bray",
          "[effects][water][seismic][fos]") {
  const serial_threads serial;
  const double W = density * g * pl_b * pl_h, A = pl_b;
  // Water only in the joint (free faces off): the level 0.8 m above the base's centre wets both
  // base points (z = -/+ 0.5 m), so U = gamma_w A z_w exactly (the pressure is linear along the
  // base and the two corner points carry A / 2 each: the trapezoid rule is exact).
  const double z_w = 0.8, U = gamma_w * A * z_w;
  struct trial {
    double zw, kh, kv;
  };
  for (const trial t : {trial{-10, 0, 0}, trial{z_w, 0, 0}, trial{z_w, 0.1, 0}, trial{z_w, 0.2, 0},
                        trial{z_w, 0.1, 0.1}}) {
    auto m = block_on_plane();
    fdem::joint_water water = fdem::joint_water::with(fdem::water_table::level(t.zw));
    water.free_faces = false;
    fdem::pseudo_static quake;
    quake.kh = t.kh;
    quake.kv = t.kv;
    const auto report = fdem::apply_effects(m, 1, water, quake);
    const double u = t.zw > 0 ? U : 0.0;
    const double want = plane_closed_form(W, A, u, t.kh, t.kv);
    const auto r = fos_of(m);
    INFO("z_w " << t.zw << ", kh " << t.kh << ", kv " << t.kv << ": DEM F " << r.fos << " ["
                << r.stable_factor << ", " << r.failed_factor << "], Hoek & Bray " << want << "; "
                << r.reason);
    REQUIRE(r.found);
    // 2 %: the figure. The rigid block's threshold is the closed form (both base points
    // stay in compression and slip together, test_factor_of_safety's incline), so what is left
    // is the bracket's half width (0.002) and the verdict of trials next to the threshold.
    CHECK(std::abs(r.fos / want - 1) < 0.02);
    // The loads are what the closed form assumes: U, kh W sin(psi) and kv W cos(psi) off the
    // plane (along its upward normal n), kh W cos(psi) and -kv W sin(psi) down it (along -d).
    const auto f = m.external_force(1);
    const vec2 n(-std::sin(pl_psi), std::cos(pl_psi)), d(std::cos(pl_psi), std::sin(pl_psi));
    CHECK(f.dot(n) ==
          Approx(u + t.kv * W * std::cos(pl_psi) + t.kh * W * std::sin(pl_psi)).margin(1e-9 * W));
    CHECK(-f.dot(d) ==
          Approx(t.kh * W * std::cos(pl_psi) - t.kv * W * std::sin(pl_psi)).margin(1e-9 * W));
    // One note per effect that acts (the water's says whether it touched a block).
    CHECK(report.notes.size() == 1u + (t.kh > 0 || t.kv > 0 ? 1u : 0u));
    CHECK(report.notes[0].touched() == (t.zw > 0));
  }
}
