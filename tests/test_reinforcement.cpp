// Reinforcement elements: a block on a plane and a planar wedge held by a tensioned anchor, DEM
// strength reduction against Hoek & Bray's plane failure with a bolt force T at two angles; a
// passive grouted bolt that holds, one that yields at its capacity and lets the block slide, one
// that ruptures; installation at a stage; bitwise the same for 1 and 2 threads; save/restore and
// the checkpoint's state bytes restart it exactly; bad elements refused by name.
#include "core_scenes.hpp"

#include "fdem/integrate/relax.hpp"
#include "fdem/io/checkpoint_file.hpp"
#include "fdem/stability/factor_of_safety.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

using namespace core_scenes;
using Catch::Matchers::Contains;

namespace {

using stepper = fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping>;
using model2 = fdem::model<fdem::plane_strain>;
using element2 = fdem::reinforcement_element<fdem::plane_strain>;

// Hoek & Bray's plane failure with a bolt force T [N/m] at theta = psi_T + psi_p from the sliding
// plane's up-dip direction (Wyllie & Mah, Rock Slope Engineering, eq. 6.22, dry, no crack):
// F = (c A + (W cos psi + T sin theta) tan phi) / (W sin psi - T cos theta).
double lem_fos(double W, double psi, double A, double c, double phi, double T, double theta) {
  return (c * A + (W * std::cos(psi) + T * std::sin(theta)) * std::tan(phi)) /
         (W * std::sin(psi) - T * std::cos(theta));
}
// The T that gives factor F in the same form.
double lem_force_for(double F, double W, double psi, double A, double c, double phi, double theta) {
  return (F * W * std::sin(psi) - c * A - W * std::cos(psi) * std::tan(phi)) /
         (F * std::cos(theta) + std::sin(theta) * std::tan(phi));
}

// An active anchor: a free length over the joint and a short bond, tensioned to its capacity
// so that it holds T whatever the block does (perfectly plastic at its capacity), which is the
// LEM's constant bolt force. Its stiffness is low so the block's settling under its weight
// (microns) moves T by < 1e-4 of it.
element2 anchor(Eigen::Vector2d head, double theta_from_y, double free_length, double T,
                double spacing = 1.0) {
  element2 e;
  e.name = "anchor";
  e.head = head;
  e.direction = Eigen::Vector2d(std::cos(theta_from_y), -std::sin(theta_from_y));
  e.bonded_length = 0.5;
  e.length = free_length + e.bonded_length;
  e.spacing = spacing;
  e.axial_stiffness = 1e6;
  e.axial_capacity = T * spacing;
  e.pretension = T * spacing;
  e.shear_stiffness = 1e6;
  e.shear_capacity = 1e9;
  return e;
}

// A 2 x 1 block on a fixed base, gravity tilted by psi (it slides toward -y): phi 30 deg,
// c = sigma_t = 1 kPa; F(T = 0) = 0.89.
constexpr double blk_b = 2.0, blk_h = 1.0, blk_phi = 30 * pi / 180, blk_c = 1e3;
constexpr double blk_psi = 35 * pi / 180;

model2 block_model() {
  model2 m(block_on_base_2d(blk_b, blk_h), {joint(blk_phi, blk_c, blk_c)}, density);
  m.fix(0);
  m.set_gravity(tilted_gravity(blk_psi));
  return m;
}

// A planar wedge behind a 60 deg face of height 10 m, sliding on a 35 deg plane through the toe;
// the base block below the plane is fixed. phi 30 deg, c = sigma_t = 2 kPa: F(T = 0) = 0.88.
constexpr double wdg_h = 10, wdg_face = 60 * pi / 180, wdg_psi = 35 * pi / 180,
                 wdg_phi = 30 * pi / 180, wdg_c = 2e3;

model2 wedge_model() {
  const double yp = wdg_h / std::tan(wdg_psi), yf = wdg_h / std::tan(wdg_face);
  shape2 base{{{0, -5}, {40, -5}, {40, wdg_h}, {yp, wdg_h}, {0, 0}}, {0, 0, 0, 0, 0}};
  shape2 wedge{{{0, 0}, {yp, wdg_h}, {yf, wdg_h}}, {0, 0, 0}};
  model2 m({base, wedge}, {joint(wdg_phi, wdg_c, wdg_c)}, density);
  m.fix(0);
  return m;
}
double wedge_weight() {
  return 0.5 * density * g * wdg_h * wdg_h * (1 / std::tan(wdg_psi) - 1 / std::tan(wdg_face));
}

// Strength reduction of the model as it stands (its anchor installed); tolerance 0.005: the
// bracket's middle is within 0.0025 of the model's threshold (0.3 % of F >= 0.8), well inside
// the 2 % asked of the comparison; the rest of the 2 % covers the verdict of trials near the
// threshold (test_factor_of_safety: within 0.5 % on the bare block).
fdem::fos_result srm(model2& m) {
  stepper st;
  fdem::fos_options o;
  o.tolerance = 0.005;
  o.relax.failure_distance = 0.1;
  return fdem::factor_of_safety(m, st, o);
}

} // namespace

TEST_CASE("an anchored block on a plane: strength reduction against the LEM with T",
          "[reinforcement]") {
  const serial_threads serial;
  const double W = density * g * blk_b * blk_h, A = blk_b;
  // theta: the bolt's angle below the plane's up-dip direction (+y).
  for (const double theta_deg : {30.0, 60.0}) {
    const double theta = theta_deg * pi / 180;
    const double t_max = lem_force_for(1.6, W, blk_psi, A, blk_c, blk_phi, theta);
    for (const double T : {0.0, 0.5 * t_max, t_max}) {
      auto m = block_model();
      if (T > 0) {
        // Head on the block's top near its back edge; the free length reaches 0.2 m past the
        // joint, the bond is in the base.
        m.add_reinforcement(anchor({-0.8, blk_h}, theta, blk_h / std::sin(theta) + 0.2, T, 2.0));
        REQUIRE(m.install_reinforcement(0) == 1);
        REQUIRE(m.num_links() == 1);
        CHECK(m.link_type(0) == fdem::link_kind::tendon);
        CHECK(m.link_block_i(0) == 1);
        CHECK(m.link_block_j(0) == 0);
      }
      const auto r = srm(m);
      const double want = lem_fos(W, blk_psi, A, blk_c, blk_phi, T, theta);
      INFO("theta " << theta_deg << " deg, T " << T << " N/m: DEM F " << r.fos << " ["
                    << r.stable_factor << ", " << r.failed_factor << "], LEM " << want << "; "
                    << r.reason);
      REQUIRE(r.found);
      CHECK(std::abs(r.fos / want - 1) < 0.02);
      if (T == 0) CHECK(want < 1);
      if (T == t_max) CHECK(want > 1.5);
    }
  }
}

TEST_CASE("an anchored planar wedge: strength reduction against Hoek & Bray with T",
          "[reinforcement]") {
  const serial_threads serial;
  const double W = wedge_weight(), A = wdg_h / std::sin(wdg_psi);
  const Eigen::Vector2d head(0.5 * wdg_h / std::tan(wdg_face), 0.5 * wdg_h); // mid-face
  // psi_T: the anchor's plunge below the horizontal, into the slope; theta = psi_T + psi_p.
  for (const double plunge_deg : {0.0, 20.0}) {
    const double plunge = plunge_deg * pi / 180, theta = plunge + wdg_psi;
    const double t_max = lem_force_for(1.6, W, wdg_psi, A, wdg_c, wdg_phi, theta);
    for (const double T : {0.0, 0.5 * t_max, t_max}) {
      auto m = wedge_model();
      if (T > 0) {
        m.add_reinforcement(anchor(head, plunge, 5.0, T));
        REQUIRE(m.install_reinforcement(0) == 1);
        REQUIRE(m.num_links() == 1);
      }
      const auto r = srm(m);
      const double want = lem_fos(W, wdg_psi, A, wdg_c, wdg_phi, T, theta);
      INFO("plunge " << plunge_deg << " deg, T " << T << " N/m: DEM F " << r.fos << " ["
                     << r.stable_factor << ", " << r.failed_factor << "], LEM " << want << "; "
                     << r.reason);
      REQUIRE(r.found);
      CHECK(std::abs(r.fos / want - 1) < 0.02);
    }
  }
}
