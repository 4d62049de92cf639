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
/// pseudo-static kh W (out of the face, down the dip's direction) and kv W (up for kv > 0):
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
                        trial{z_w, 0.1, 0.1}, trial{z_w, 0.1, -0.1}}) {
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

namespace {

// Hoek & Bray's plane failure: a face at psi_f 60 deg, 10 m high, its toe at the origin where
// the sliding plane (psi_p 30 deg) daylights; a vertical tension crack at y = 10 m down to the
// plane, open (a 5 cm gap to the fixed rock behind it, so its faces are against free water).
constexpr double hb_H = 10, hb_psi_f = 60 * pi / 180, hb_psi_p = 30 * pi / 180, hb_yt = 10,
                 hb_phi = 35 * pi / 180, hb_c = 40e3, hb_gap = 0.05;

struct hb_scene {
  fdem::model<fdem::plane_strain> model;
  double W, A, crack_depth;
  vec2 daylight, crack_base;
};

hb_scene hoek_bray_scene() {
  const double tp = std::tan(hb_psi_p), yc = hb_H / std::tan(hb_psi_f), Y = 16, d = 4;
  const double yb = hb_yt + hb_gap;
  const vec2 D(0, 0), B(hb_yt, hb_yt * tp), T(hb_yt, hb_H), C(yc, hb_H);
  std::vector<shape2> shapes{
      {{vec2(0, -d), vec2(Y, -d), vec2(Y, Y * tp), D}, {-1, -1, 0, -1}}, // base
      {{vec2(yb, yb * tp), vec2(Y, Y * tp), vec2(Y, hb_H), vec2(yb, hb_H)}, {0, -1, -1, -1}},
      {{D, B, T, C}, {0, -1, -1, -1}}}; // the sliding block
  fdem::model<fdem::plane_strain> m(shapes, {joint(hb_phi, hb_c, hb_c)}, density);
  m.fix(0);
  m.fix(1);
  hb_scene s{std::move(m), 0, (B - D).norm(), hb_H - B.y(), D, B};
  s.W = density * g * fdem::geometry::signed_area(shapes[2].outline);
  return s;
}

/// Hoek & Bray (Rock Slope Engineering, plane failure with a tension crack in the upper surface):
///   U = gamma_w z_w A / 2, V = gamma_w z_w^2 / 2,
///   F = (c A + (W cos psi_p - U - V sin psi_p - kh W sin psi_p) tan phi)
///       / (W sin psi_p + V cos psi_p + kh W cos psi_p).
double hoek_bray_closed_form(const hb_scene& s, double z_w, double kh) {
  const double U = 0.5 * gamma_w * z_w * s.A, V = 0.5 * gamma_w * z_w * z_w;
  const double sp = std::sin(hb_psi_p), cp = std::cos(hb_psi_p);
  return (hb_c * s.A + (s.W * cp - U - V * sp - kh * s.W * sp) * std::tan(hb_phi)) /
         (s.W * sp + V * cp + kh * s.W * cp);
}

} // namespace

TEST_CASE("Hoek & Bray's planar wedge with a water-filled tension crack: U, V and kh",
          "[effects][water][seismic][fos]") {
  const serial_threads serial;
  struct trial {
    double fill, kh; // the crack's water depth as a fraction of its depth
  };
  for (const trial t : {trial{0, 0}, trial{0.5, 0}, trial{1, 0}, trial{1, 0.1}}) {
    auto s = hoek_bray_scene();
    const double z_w = t.fill * s.crack_depth;
    // The named distribution: full pressure at the crack's base, falling linearly along the
    // plane to 0 at the daylight point, hydrostatic in the crack.
    const auto water = fdem::joint_water::with(
        fdem::water_table::hoek_bray(s.daylight, s.crack_base, z_w), gamma_w);
    fdem::pseudo_static quake;
    quake.kh = t.kh;
    fdem::apply_effects(s.model, 1, water, quake);
    const double want = hoek_bray_closed_form(s, z_w, t.kh);
    const auto r = fos_of(s.model);
    INFO("crack " << t.fill * 100 << " % full (z_w " << z_w << " m), kh " << t.kh << ": DEM F "
                  << r.fos << " [" << r.stable_factor << ", " << r.failed_factor
                  << "], Hoek & Bray " << want << "; " << r.reason);
    REQUIRE(r.found);
    // 2 %: as for the block on a plane (a rigid block sliding on its two base points).
    CHECK(std::abs(r.fos / want - 1) < 0.02);
    // The water's resultant on the block is -(U n + V e_y) exactly: U along the plane's upward
    // normal, V out of the face (the corner points integrate the linear pressure exactly).
    const double U = 0.5 * gamma_w * z_w * s.A, V = 0.5 * gamma_w * z_w * z_w;
    const vec2 n(-std::sin(hb_psi_p), std::cos(hb_psi_p));
    const vec2 want_f = U * n + vec2(-V - t.kh * s.W, 0);
    CHECK((s.model.external_force(2) - want_f).norm() <= 1e-9 * s.W);
  }
}

namespace {

/// The normal force [N/m or N] the springs of contact c carry (compression positive).
template <class Model> double spring_normal_force(const Model& m, int c) {
  const auto& mat = m.materials()[static_cast<std::size_t>(m.contact_material(c))];
  double f = 0;
  for (int k = 0; k < Model::P; ++k)
    f -= mat.normal_stiffness * m.point_area(c, k) * m.normal_opening(c, k);
  return f;
}

template <class Model> double point_normal_force(const Model& m, int c, int k) {
  const auto& mat = m.materials()[static_cast<std::size_t>(m.contact_material(c))];
  return -mat.normal_stiffness * m.point_area(c, k) * m.normal_opening(c, k);
}

} // namespace

TEST_CASE("surcharge: a pressure on a block on a plane adds to W in Hoek & Bray's F",
          "[effects][surcharge][fos]") {
  const serial_threads serial;
  auto m = block_on_plane();
  // The block's top edge spans y in [-cos psi - sin psi, cos psi - sin psi] (h = 1): a pressure
  // of 20 kPa on 1 m of it in plan.
  const double q = 20e3, y0 = -0.9, y1 = 0.1, Q = q * (y1 - y0);
  fdem::surcharge s;
  s.pressures.push_back({y0, y1, q});
  const auto report = fdem::apply_effects(m, 1, s);
  REQUIRE(report.notes.size() == 1);
  CHECK(report.notes[0].touched());
  CHECK(report.notes[0].complete());
  CHECK(report.notes[0].blocks == 1);
  CHECK((m.external_force(1) - vec2(0, -Q)).norm() <= 1e-9 * Q);
  // (c A + (W + Q) cos psi tan phi) / ((W + Q) sin psi): the load is vertical, on the block.
  const double W = density * g * pl_b * pl_h + Q;
  const double want =
      (pl_c * pl_b + W * std::cos(pl_psi) * std::tan(pl_phi)) / (W * std::sin(pl_psi));
  const auto r = fos_of(m);
  INFO("DEM F " << r.fos << ", closed form " << want << "; " << r.reason);
  REQUIRE(r.found);
  CHECK(std::abs(r.fos / want - 1) < 0.02); // as the block on a plane above
}

TEST_CASE("surcharge: a line load's point of action (the lever rule) and loads off the ground",
          "[effects][surcharge]") {
  const serial_threads serial;
  fdem::model<fdem::plane_strain> m(block_on_base_2d(2.0, 1.0), {joint(pl_phi, pl_c, pl_c)},
                                    density);
  m.fix(0);
  const double Q = 30e3, a = 0.5, W = density * g * 2.0;
  fdem::surcharge s;
  s.lines.push_back({a, Q});
  s.lines.push_back({100.0, Q});           // beyond the model: touches no block
  s.pressures.push_back({0.0, 20.0, 1e3}); // 1 m on the block, 4 m on the base, 15 m off
  const auto report = fdem::apply_effects(m, 1, s);
  REQUIRE(report.notes.size() == 3);
  CHECK(report.notes[0].touched());
  CHECK(!report.notes[1].touched());
  CHECK(report.notes[1].placed == 0);
  REQUIRE(report.untouched().size() == 1);
  CHECK(report.untouched()[0].item == 1);
  // The base (block 0) spans y in [-10, 10]: 10 m of the 20 m strip is placed, on both blocks.
  CHECK(report.notes[2].placed == Approx(1e4).epsilon(1e-12));
  CHECK(report.notes[2].blocks == 2);
  CHECK(!report.notes[2].complete());
  stepper st;
  REQUIRE(fdem::relax(st, m).verdict == fdem::verdict::stable);
  // Two base points at y = -1 and +1 under W at the centre, Q at y = 0.5 and 1 kPa on y in
  // [0, 1]: the lever rule gives each point's share.
  const double P = 1e3, right = W / 2 + Q * (0.5 + a / 2) + P * (0.5 + 0.25),
               left = W / 2 + Q * (0.5 - a / 2) + P * (0.5 - 0.25);
  REQUIRE(m.num_contacts() == 1);
  const int kr = m.point_position(0, 0).x() > 0 ? 0 : 1;
  // 1e-4: relax()'s equilibrium (unbalanced force ratio 1e-5 of the weight by default).
  CHECK(point_normal_force(m, 0, kr) == Approx(right).epsilon(1e-4));
  CHECK(point_normal_force(m, 0, 1 - kr) == Approx(left).epsilon(1e-4));
}

TEST_CASE("surcharge in 3D: a pressure over a block's top in plan", "[effects][surcharge]") {
  const serial_threads serial;
  fdem::model<fdem::space_3d> m(block_on_base_3d(2.0, 1.0, 1.0), {joint(pl_phi, pl_c, pl_c)},
                                density);
  m.fix(0);
  fdem::surcharge s;
  // x in [-0.5, 0.5], y in [0, 1]: half of the block's top (1 x 2 m in plan), 10 kPa.
  s.pressures.push_back({0.0, 1.0, 1e4, -0.5, 0.5});
  const auto report = fdem::apply_effects(m, 1, s);
  REQUIRE(report.notes.size() == 1);
  CHECK(report.notes[0].complete());
  const auto f = m.external_force(1);
  CHECK((f - vec3(0, 0, -1e4)).norm() <= 1e-9 * 1e4);
  // Through (0, 0.5, 1): moment about the centroid (0, 0, 0.5) is r x f = (0.5 * -1e4, 0, 0).
  CHECK((m.external_moment(1) - vec3(-0.5e4, 0, 0)).norm() <= 1e-9 * 1e4);
}

TEST_CASE("a submerged block: the springs carry W - gamma_w V (buoyancy)", "[effects][water]") {
  const serial_threads serial;
  const double b = 2.0, h = 1.0;
  for (const double level : {3.0, 0.4}) {
    const double wet = std::min(level, h);
    {
      fdem::model<fdem::plane_strain> m(block_on_base_2d(b, h), {joint(pl_phi, pl_c, pl_c)},
                                        density);
      m.fix(0);
      fdem::apply_effects(m, 0, fdem::joint_water::with(fdem::water_table::level(level)));
      const double buoyancy = gamma_w * b * wet, W = density * g * b * h;
      // The water's resultant on the block: the base's lump points, the free top and sides.
      CHECK((m.external_force(1) - vec2(0, buoyancy)).norm() <= 1e-9 * W);
      CHECK(std::abs(m.external_moment(1)(0)) <= 1e-9 * W);
      stepper st;
      REQUIRE(fdem::relax(st, m).verdict == fdem::verdict::stable);
      INFO("plane strain, level " << level);
      CHECK(spring_normal_force(m, 0) == Approx(W - buoyancy).epsilon(1e-4)); // relax()'s 1e-5
      // The pore pressure at the base points: gamma_w z_w.
      for (int k = 0; k < 2; ++k)
        CHECK(m.point_pore_pressure(0, k) == Approx(gamma_w * level));
    }
    {
      fdem::model<fdem::space_3d> m(block_on_base_3d(b, h, 1.0), {joint(pl_phi, pl_c, pl_c)},
                                    density);
      m.fix(0);
      fdem::apply_effects(m, 0, fdem::joint_water::with(fdem::water_table::level(level)));
      const double buoyancy = gamma_w * b * wet, W = density * g * b * h;
      CHECK((m.external_force(1) - vec3(0, 0, buoyancy)).norm() <= 1e-9 * W);
      CHECK(m.external_moment(1).norm() <= 1e-9 * W);
      stepper st;
      REQUIRE(fdem::relax(st, m).verdict == fdem::verdict::stable);
      INFO("3D, level " << level);
      CHECK(spring_normal_force(m, 0) == Approx(W - buoyancy).epsilon(1e-4));
    }
  }
}

TEST_CASE("uplift beyond the weight: the tension cut-off acts on the effective force",
          "[effects][water]") {
  const serial_threads serial;
  // Water in the joint only, 3 m of head: U = gamma_w b 3 = 58.9 kN/m on a block of W = 52.0
  // kN/m. The springs must carry W - U = -6.9 kN/m of tension: a bond of sigma_t b = 20 kN/m
  // holds it, one of 2 kN/m breaks and the block lifts off. (The loads start at once: the first
  // swing of the undamped-at-first springs reaches up to twice the static tension, so the bond
  // that holds has three times it.)
  const double b = 2.0, W = density * g * b, U = gamma_w * b * 3.0;
  for (const double tensile : {10e3, 1e3}) {
    fdem::model<fdem::plane_strain> m(block_on_base_2d(b, 1.0), {joint(pl_phi, pl_c, tensile)},
                                      density);
    m.fix(0);
    auto water = fdem::joint_water::with(fdem::water_table::level(3.0));
    water.free_faces = false;
    fdem::apply_effects(m, 0, water);
    stepper st;
    const auto r = fdem::relax(st, m);
    INFO("sigma_t " << tensile << ": " << r.reason);
    if (tensile * b > U - W) {
      REQUIRE(r.verdict == fdem::verdict::stable);
      CHECK(spring_normal_force(m, 0) == Approx(W - U).epsilon(1e-3));
      CHECK(m.broken_points().empty());
    } else {
      CHECK(r.verdict != fdem::verdict::stable);
      CHECK(m.broken_points().size() == 2);
      CHECK(m.displacement(1).y() > 0.01); // lifted (z up)
    }
  }
}

namespace {

/// A plane-strain slope of a few hundred blocks (three sets, c 2 kPa, phi 28 deg) with its base
/// and back fixed.
fdem::model<fdem::plane_strain> small_slope() {
  auto set = [](double dir, double dip, double spacing, double offset) {
    fdem::joint_set s;
    s.dip_direction = dir;
    s.dip = dip;
    s.spacing = spacing;
    s.offset = offset;
    s.material = joint(28 * pi / 180, 2e3, 1e3);
    return s;
  };
  const std::vector<fdem::joint_set> sets{set(3 * pi / 2, 55 * pi / 180, 0.3, 0.05),
                                          set(pi / 2, 35 * pi / 180, 0.24, 0.1),
                                          set(0.0, pi / 2, 0.5, 0.0)};
  const fdem::prism_domain dom{{{0, 0}, {7, 0}, {7, 4}, {4, 4}, {0, 0.6}}, 1.0};
  fdem::generation_options opt;
  opt.clip = true;
  fdem::model<fdem::plane_strain> m(fdem::generate_plane_strain(sets, dom, opt), density);
  for (int b = 0; b < m.num_blocks(); ++b)
    if (m.centroid(b).y() < 0.3 || m.centroid(b).x() > 6.7) m.fix(b);
  return m;
}

/// Water at 2 m behind the face falling to 0.3 m at the toe, kh 0.1 and a crest surcharge.
template <class Model> fdem::effects_report wet_shaken_loaded(Model& m) {
  const auto water = fdem::joint_water::with(
      fdem::water_table::section({vec2(0, 0.3), vec2(3, 1.5), vec2(7, 2.0)}));
  fdem::pseudo_static quake;
  quake.kh = 0.1;
  fdem::surcharge s;
  s.pressures.push_back({4.5, 6.0, 20e3});
  return fdem::apply_effects(m, 1, water, quake, s);
}

} // namespace

#ifdef _OPENMP
TEST_CASE("effects on: 1 and 2 threads step bitwise alike", "[effects][determinism]") {
  const int saved = fdem::parallel::max_threads();
  std::vector<std::vector<double>> runs;
  for (int threads : {1, 2}) {
    auto m = small_slope();
    REQUIRE(m.num_blocks() >= 300);
    const auto report = wet_shaken_loaded(m);
    REQUIRE(report.untouched().empty());
    REQUIRE(m.has_external_loads());
    fdem::parallel::set_threads(threads);
    stepper st;
    st.min_parallel_contacts = 0; // a team of two even where one would be quicker
    st.do_steps(m, m.stable_time_step(0.8), 300);
    fdem::parallel::set_threads(saved);
    std::vector<double> state;
    for (int b = 0; b < m.num_blocks(); ++b) {
      for (int d = 0; d < 2; ++d) {
        state.push_back(m.displacement(b)(d));
        state.push_back(m.velocity(b)(d));
      }
      state.push_back(m.rotation(b)(0));
    }
    for (int c = 0; c < m.num_contacts(); ++c)
      for (int k = 0; k < 2; ++k)
        state.push_back(m.point_shear_force(c, k));
    runs.push_back(state);
  }
  double umax = 0;
  for (std::size_t k = 0; k < runs[0].size(); k += 5)
    umax = std::max(umax, std::abs(runs[0][k]));
  CHECK(umax > 1e-6); // the loads moved something
  CHECK(runs[0] == runs[1]);
}
#endif

TEST_CASE("the loads are part of the saved state, the checkpoint and the energy",
          "[effects][checkpoint]") {
  const serial_threads serial;
  auto m = small_slope();
  const auto dry = m.save();
  CHECK(dry.loads.empty());
  CHECK(dry.pore.empty());
  const auto dry_print = fdem::io::fingerprint(m);
  wet_shaken_loaded(m);
  const auto wet = m.save();
  REQUIRE(wet.loads.size() == static_cast<std::size_t>(m.num_blocks()) * 3);
  REQUIRE(wet.pore.size() == static_cast<std::size_t>(m.num_contacts()) * 2);
  CHECK(fdem::io::fingerprint(m) != dry_print);
  // restore() brings back the state's loads, also "none".
  m.restore(dry);
  CHECK(!m.has_external_loads());
  CHECK(!m.has_pore_pressures());
  m.restore(wet);
  CHECK(m.save().loads == wet.loads);
  CHECK(m.save().pore == wet.pore);
  // The checkpoint's state round trip.
  fdem::io::byte_writer w;
  fdem::io::put_state(w, wet);
  fdem::io::byte_reader r(w.bytes(), "memory");
  const auto back = fdem::io::get_state<fdem::plane_strain, double>(r);
  CHECK(r.done());
  CHECK(back.loads == wet.loads);
  CHECK(back.pore == wet.pore);
  // Energy: the loads' potential -F.u - M.theta is in the gravity term.
  stepper st;
  st.do_steps(m, m.stable_time_step(0.8), 200);
  double want = 0;
  for (int b = 0; b < m.num_blocks(); ++b) {
    if (!m.is_active(b)) continue;
    want -= (density * m.measure(b) * m.gravity().tail<2>()).dot(m.displacement(b));
    want -= m.external_force(b).dot(m.displacement(b)) + m.external_moment(b)(0) * m.rotation(b)(0);
  }
  CHECK(m.energy().gravity == Approx(want).epsilon(1e-9));
  // Cleared (or all zeros): no loads, the dry path.
  fdem::clear_effects(m);
  CHECK(!m.has_external_loads());
  fdem::apply_effects(m, 0, fdem::joint_water::with(fdem::water_table::level(-100.0)));
  CHECK(!m.has_external_loads());
  CHECK(!m.has_pore_pressures());
}

namespace {

/// Records every point context it is called with (the test reads them back).
struct context_record {
  double y, z, pore;
};
std::vector<context_record>* recorded = nullptr;

/// Mohr-Coulomb that asks for the point's context: it must run scalar, with the context.
struct recording_strength : fdem::mohr_coulomb<fdem::keep_cohesion> {
  static constexpr bool needs_context = true;
  template <int NS, class T, int D>
  static void apply(const fdem::material_coeffs<T>& m, T area, T dun, T& fn, T* fs,
                    std::uint8_t& flags, const fdem::lump_point_context<T, D>& ctx) {
    if (recorded) recorded->push_back({ctx.position[0], ctx.position[1], ctx.pore_pressure});
    fdem::mohr_coulomb<fdem::keep_cohesion>::apply<NS>(m, area, dun, fn, fs, flags);
  }
};
using recording_law = fdem::contact_law<recording_strength>;

struct no_lanes_strength : fdem::mohr_coulomb<fdem::keep_cohesion> {
  static constexpr bool lanes = false;
};

} // namespace

TEST_CASE("the law's point context: position and pore pressure, and the lanes from the traits",
          "[effects][law]") {
  // The fast path follows the slots' traits: stock laws keep it; a slot that says no, or one
  // that needs the context, runs the per-point law.
  static_assert(fdem::detail::stock_law<fdem::mohr_coulomb_law>::value);
  static_assert(fdem::detail::stock_law<fdem::brittle_mohr_coulomb_law>::value);
  static_assert(fdem::detail::stock_law<fdem::linear_elastic_law>::value);
  static_assert(fdem::detail::stock_law<
                fdem::contact_law<fdem::mohr_coulomb<>, fdem::contact_dashpot>>::value);
  static_assert(!fdem::detail::stock_law<fdem::contact_law<no_lanes_strength>>::value);
  static_assert(!fdem::detail::stock_law<recording_law>::value);
  static_assert(recording_law::needs_context && !fdem::mohr_coulomb_law::needs_context);
  const serial_threads serial;
  auto m = small_slope();
  wet_shaken_loaded(m);
  std::vector<context_record> got;
  recorded = &got;
  fdem::dynamic_relaxation<recording_law, fdem::local_damping> st;
  st.do_steps(m, m.stable_time_step(0.8), 1);
  recorded = nullptr;
  CHECK(st.simd_in_use() == fdem::simd_isa::scalar);
  // Every point of every active contact once, in contact order.
  REQUIRE(got.size() == static_cast<std::size_t>(m.num_active_contacts()) * 2);
  std::size_t q = 0, wet = 0;
  double worst = 0;
  std::vector<int> order(m.active_contacts().begin(), m.active_contacts().end());
  for (int c : order)
    for (int k = 0; k < 2; ++k, ++q) {
      const auto p = m.point_position(c, k);
      worst = std::max(worst, std::abs(got[q].y - p.x()) + std::abs(got[q].z - p.y()));
      CHECK(got[q].pore == m.point_pore_pressure(c, k));
      wet += got[q].pore > 0 ? 1 : 0;
    }
  CHECK(worst < 1e-12);
  CHECK(wet > 10);
  // Same physics as the stock law: bitwise the same step on the scalar kernel.
  auto a = small_slope(), b = small_slope();
  wet_shaken_loaded(a);
  wet_shaken_loaded(b);
  fdem::dynamic_relaxation<recording_law, fdem::local_damping> sa;
  stepper sb;
  sb.simd = fdem::simd_isa::scalar;
  sa.do_steps(a, a.stable_time_step(0.8), 50);
  sb.do_steps(b, b.stable_time_step(0.8), 50);
  for (int blk = 0; blk < a.num_blocks(); ++blk)
    CHECK(a.displacement(blk) == b.displacement(blk));
}

TEST_CASE("effects: bad input is refused by name", "[effects][bad_input]") {
  auto m = block_on_plane();
  fdem::pseudo_static q;
  q.kh = 1.0;
  CHECK_THROWS_WITH(fdem::apply_effects(m, 0, q),
                    Contains("pseudo_static.kh") && Contains("[0, 1)"));
  q.kh = 0.1;
  q.kv = NAN;
  CHECK_THROWS_WITH(fdem::apply_effects(m, 0, q), Contains("pseudo_static.kv"));
  q.kv = -1.0;
  CHECK_THROWS_WITH(fdem::apply_effects(m, 0, q),
                    Contains("pseudo_static.kv") && Contains("(-1, 1)"));
  q.kv = 0;
  q.direction = Eigen::Vector3d(1, 0, 0);
  CHECK_THROWS_WITH(fdem::apply_effects(m, 0, q), Contains("x = 0 in plane strain"));
  q.direction = Eigen::Vector3d(0, -1, 0.5);
  CHECK_THROWS_WITH(fdem::apply_effects(m, 0, q), Contains("horizontal"));
  CHECK_THROWS_WITH(fdem::water_table::section({vec2(0, 1), vec2(2, 1), vec2(1, 2)}),
                    Contains("water surface point y") && Contains("single-valued"));
  CHECK_THROWS_WITH(fdem::water_table::section({vec2(0, 1)}), Contains("at least 2"));
  CHECK_THROWS_WITH(fdem::water_table::level(NAN), Contains("water level z"));
  auto w = fdem::joint_water::with(fdem::water_table::level(1.0), 0.0);
  CHECK_THROWS_WITH(fdem::apply_effects(m, 0, w), Contains("joint_water.unit_weight"));
  fdem::surcharge s;
  s.pressures.push_back({1.0, 1.0, 1e3});
  CHECK_THROWS_WITH(fdem::apply_effects(m, 0, s),
                    Contains("surcharge.pressures[0].y1") && Contains("nonzero extent"));
  s.pressures[0] = {0.0, 1.0, -1e3};
  CHECK_THROWS_WITH(fdem::apply_effects(m, 0, s), Contains("surcharge.pressures[0].pressure"));
  s.pressures.clear();
  s.lines.push_back({NAN, 1e3});
  CHECK_THROWS_WITH(fdem::apply_effects(m, 0, s), Contains("surcharge.lines[0].y"));
  // Effects need z up.
  m.set_gravity(tilted_gravity(0.3));
  CHECK_THROWS_WITH(fdem::apply_effects(m, 0, fdem::joint_water::with(fdem::water_table::level(1))),
                    Contains("must point along -z"));
  // Nothing was set by a refused call.
  CHECK(!m.has_external_loads());
}

TEST_CASE("water under a sloping surface: the integrals over faces and joints are exact",
          "[effects][water]") {
  // A block entirely below the surface z_w = 3 + s y: the water's resultant on it is
  // -gamma_w V grad(z_w - z) = gamma_w V (-s e_y + e_z) (the divergence theorem over the block;
  // the base's lump points carry the linear pressure exactly), whatever form the surface takes.
  const double s = 0.2, b = 2.0, h = 1.0, V = b * h;
  const auto section = fdem::water_table::section({vec2(-10, 3 - 10 * s), vec2(10, 3 + 10 * s)});
  {
    fdem::model<fdem::plane_strain> m(block_on_base_2d(b, h), {joint(pl_phi, pl_c, pl_c)}, density);
    m.fix(0);
    fdem::apply_effects(m, 0, fdem::joint_water::with(section));
    CHECK((m.external_force(1) - gamma_w * V * vec2(-s, 1)).norm() <= 1e-9 * gamma_w * V);
  }
  std::vector<double> z;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i)
      z.push_back(3 + s * (-10 + 10 * j));
  for (const auto& w : {section, fdem::water_table::grid(-10, 10, 3, -10, 10, 3, z),
                        fdem::water_table::surface([s](double, double y) { return 3 + s * y; })}) {
    fdem::model<fdem::space_3d> m(block_on_base_3d(b, h, 1.0), {joint(pl_phi, pl_c, pl_c)},
                                  density);
    m.fix(0);
    fdem::apply_effects(m, 0, fdem::joint_water::with(w));
    INFO("water table kind " << static_cast<int>(w.type()));
    CHECK((m.external_force(1) - gamma_w * V * vec3(0, -s, 1)).norm() <= 1e-9 * gamma_w * V);
  }
  // One table per stage: dry until from_stage, then the last table for every later stage.
  fdem::joint_water staged;
  staged.tables = {fdem::water_table::level(0.5), fdem::water_table::level(2.0)};
  staged.from_stage = 1;
  CHECK(!staged.acts_at(0));
  CHECK(staged.table_at(1).at(0, 0) == 2.0);
  CHECK(staged.table_at(7).at(0, 0) == 2.0);
  // Drawn down to a floor at z = 1 in front of a face at y = 0, joining z_w at y = 4.
  const auto d = section.drawn_down(0.0, 1.0, 4.0);
  CHECK(d.at(0, -5) == 1.0);
  CHECK(d.at(0, 2) == Approx(0.5 * (1.0 + 3 + 4 * s)));
  CHECK(d.at(0, 8) == Approx(3 + 8 * s));
}
