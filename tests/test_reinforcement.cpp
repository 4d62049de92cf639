// Reinforcement elements: a block on a plane and a planar wedge held by a tensioned anchor, DEM
// strength reduction against Hoek & Bray's plane failure with a bolt force T at two angles; a
// passive grouted bolt that holds, one that yields at its capacity and lets the block slide, one
// that ruptures; installation at a stage; bitwise the same for 1 and 2 threads; save/restore and
// the checkpoint's state bytes restart it exactly; bad elements refused by name; a pattern of
// rows down a face; the design search's anchor force against the LEM's; the anchored block in 3D.
#include "core_scenes.hpp"

#include "fdem/integrate/relax.hpp"
#include "fdem/io/checkpoint_file.hpp"
#include "fdem/lem/hoek_bray_plane.hpp"
#include "fdem/reinforcement/pattern.hpp"
#include "fdem/stability/factor_of_safety.hpp"
#include "fdem/stability/reinforcement_design.hpp"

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
      if (T == 0 && theta_deg != 30.0) continue; // the bare block: once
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
      if (T == 0 && plunge_deg != 0.0) continue; // the bare wedge: once
      auto m = wedge_model();
      if (T > 0) {
        m.add_reinforcement(anchor(head, plunge, 5.0, T));
        REQUIRE(m.install_reinforcement(0) == 1);
        REQUIRE(m.num_links() == 1);
      }
      const auto r = srm(m);
      const double want = lem_fos(W, wdg_psi, A, wdg_c, wdg_phi, T, theta);
      // The library's Hoek & Bray plane failure on the same section agrees with the closed form.
      fdem::lem::plane_failure_loads loads;
      loads.anchor = {T, plunge, fdem::lem::anchor_mode::active};
      const auto hb = fdem::lem::analyse_plane_failure({wdg_h, wdg_face, wdg_psi, 0.0},
                                                       {wdg_c, wdg_phi}, density * g, loads);
      CHECK(hb.sliding.factor_of_safety == Approx(want).epsilon(1e-12));
      INFO("plunge " << plunge_deg << " deg, T " << T << " N/m: DEM F " << r.fos << " ["
                     << r.stable_factor << ", " << r.failed_factor << "], LEM " << want << "; "
                     << r.reason);
      REQUIRE(r.found);
      CHECK(std::abs(r.fos / want - 1) < 0.02);
    }
  }
}

namespace {

// A passive fully grouted bolt at 45 deg through the block into the base, capacities per bolt
// (spacing 1 m).
element2 grouted_bolt(double capacity, fdem::reinforcement_failure failure) {
  element2 e;
  e.name = "bolt";
  e.head = Eigen::Vector2d(-0.6, blk_h);
  e.direction = Eigen::Vector2d(1, -1);
  e.length = 2.0;
  e.bonded_length = 2.0;
  e.axial_stiffness = 5e7;
  e.shear_stiffness = 2e7;
  e.axial_capacity = capacity;
  e.shear_capacity = capacity;
  e.failure = failure;
  return e;
}

fdem::relax_result relax_block(model2& m) {
  stepper st;
  fdem::relax_options o;
  o.failure_distance = 0.05;
  o.max_steps = 100000;
  return fdem::relax(st, m, o);
}

} // namespace

TEST_CASE("a passive bolt holds, yields at its capacity, or ruptures", "[reinforcement]") {
  const serial_threads serial;
  // The bare block fails (F = 0.89): its weight's drive down the plane exceeds the joint's
  // strength by 3.3 kN/m.
  const double W = density * g * blk_b * blk_h;
  const double deficit =
      W * std::sin(blk_psi) - blk_c * blk_b - W * std::cos(blk_psi) * std::tan(blk_phi);
  REQUIRE(deficit > 3e3);
  SECTION("strong enough: the block is held") {
    auto m = block_model();
    m.add_reinforcement(grouted_bolt(200e3, fdem::reinforcement_failure::yield));
    REQUIRE(m.install_reinforcement(0) == 1);
    REQUIRE(m.num_links() == 1);
    CHECK(m.link_type(0) == fdem::link_kind::crossing);
    CHECK(m.link_joint(0) >= 0); // the block/base contact
    CHECK(m.link_distance(0) == Approx(std::sqrt(2.0)).epsilon(1e-12));
    const auto r = relax_block(m);
    INFO(r.reason);
    CHECK(r.verdict == fdem::verdict::stable);
    CHECK(!(m.link_flags(0) & fdem::link_yielding));
    // The bolt carries the deficit: its force along the plane (axial and shear together) is at
    // least what the joint cannot (it is more where its normal part lifts the block).
    const Eigen::Vector2d f = m.link_force(0);
    CHECK(f.x() > 0.99 * deficit);
    CHECK(m.displacement(1).norm() < 1e-3);
  }
  SECTION("at its capacity it yields and the block slides") {
    auto m = block_model();
    const double cap = 1e3; // at most 1.6 kN/m of resistance along the plane: below the deficit
    m.add_reinforcement(grouted_bolt(cap, fdem::reinforcement_failure::yield));
    m.install_reinforcement(0);
    const auto r = relax_block(m);
    CHECK(r.verdict != fdem::verdict::stable);
    CHECK(m.displacement(1).norm() > 0.05);
    CHECK((m.link_flags(0) & fdem::link_yielding));
    // Sliding at an angle to the bolt stretches and shears it without end: both at capacity.
    CHECK(m.link_axial_force(0) == Approx(cap).epsilon(1e-9));
    CHECK(m.link_shear_force(0) == Approx(cap).epsilon(1e-9));
  }
  SECTION("with the rupture option its force drops to zero") {
    auto m = block_model();
    m.add_reinforcement(grouted_bolt(1e3, fdem::reinforcement_failure::rupture));
    m.install_reinforcement(0);
    const auto r = relax_block(m);
    CHECK(r.verdict != fdem::verdict::stable);
    CHECK((m.link_flags(0) & fdem::link_ruptured));
    CHECK(m.link_force(0).norm() == 0.0);
    CHECK(m.displacement(1).norm() > 0.05);
  }
}

TEST_CASE("an element installed at a later stage carries nothing from before", "[reinforcement]") {
  const serial_threads serial;
  auto m = block_model();
  m.set_gravity(tilted_gravity(10 * pi / 180)); // stable on its own
  auto e = anchor({-0.8, blk_h}, pi / 4, blk_h / std::sin(pi / 4) + 0.2, 5e3);
  e.install_stage = 1;
  e.axial_capacity = 2 * e.pretension;
  m.add_reinforcement(e);
  CHECK(m.install_reinforcement(0) == 0);
  CHECK(m.num_links() == 0);
  const auto before = m.save();
  REQUIRE(relax_block(m).verdict == fdem::verdict::stable);
  REQUIRE(m.displacement(1).norm() > 0); // settled under its weight
  CHECK(m.install_reinforcement(1) == 1);
  CHECK(m.reinforcement_installed(0));
  CHECK(m.link_axial_force(0) == 5e3);    // the pretension, whatever the block did before
  CHECK(m.install_reinforcement(1) == 0); // installed once
  // A state from before the installation has no links; the later state brings them back.
  const auto after = m.save();
  m.restore(before);
  CHECK(m.num_links() == 0);
  CHECK(!m.reinforcement_installed(0));
  m.restore(after);
  CHECK(m.num_links() == 1);
}

namespace {

// A train of 16 unit blocks on a tilted base, held by a horizontal grouted bolt through all of
// them (15 joints) and three 45 deg bolts into the base; big enough for the stepper to split
// the blocks between two threads.
model2 train_model() {
  std::vector<shape2> shapes{rect(-1, -1, 20, 0)};
  for (int k = 0; k < 16; ++k)
    shapes.push_back(rect(k, 0, k + 1, 1));
  model2 m(shapes, {joint(blk_phi, 0.0, 0.0)}, density);
  m.fix(0);
  m.set_gravity(tilted_gravity(32 * pi / 180));
  element2 e = grouted_bolt(20e3, fdem::reinforcement_failure::yield);
  e.name = "tie";
  e.head = Eigen::Vector2d(16, 0.5);
  e.direction = Eigen::Vector2d(-1, 0);
  e.length = e.bonded_length = 15.5;
  m.add_reinforcement(e);
  for (const double y : {2.2, 7.2, 12.2}) {
    element2 b = grouted_bolt(2e3, fdem::reinforcement_failure::rupture);
    b.name = "bolt at " + std::to_string(y);
    b.head = Eigen::Vector2d(y, 1.0);
    b.length = b.bonded_length = 2.0;
    m.add_reinforcement(b);
  }
  REQUIRE(m.install_reinforcement(0) == 4);
  return m;
}

template <class Model> std::string state_bytes(const Model& m) {
  fdem::io::byte_writer w;
  fdem::io::put_state(w, m.save());
  return w.bytes();
}

} // namespace

TEST_CASE("reinforcement: bitwise the same for 1 and 2 threads", "[reinforcement]") {
  const int saved = fdem::parallel::max_threads();
  std::string runs[2];
  for (int threads = 1; threads <= 2; ++threads) {
    fdem::parallel::set_threads(threads);
    auto m = train_model();
    // The tie crosses 15 joints; each 45 deg bolt its block's side joint and the base.
    REQUIRE(m.num_links() == 15 + 3 * 2);
    stepper st;
    st.min_parallel_contacts = 0;                    // a team even for this small model
    st.do_steps(m, 0.5 * m.stable_time_step(), 400); // two barriers a step: few steps
    runs[threads - 1] = state_bytes(m);
    // Some of the 45 deg bolts broke on the way: the rupture path is in the comparison.
    int ruptured = 0;
    for (int l = 0; l < m.num_links(); ++l)
      ruptured += (m.link_flags(l) & fdem::link_ruptured) != 0;
    CHECK(ruptured > 0);
  }
  fdem::parallel::set_threads(saved);
  CHECK(runs[0] == runs[1]);
}

TEST_CASE("reinforcement state restarts exactly from save, restore and the checkpoint bytes",
          "[reinforcement]") {
  const serial_threads serial;
  auto m = train_model();
  stepper st;
  const double dt = 0.5 * m.stable_time_step();
  st.do_steps(m, dt, 500);
  const auto mid = m.save();
  fdem::io::byte_writer w;
  fdem::io::put_state(w, mid);
  st.do_steps(m, dt, 1000);
  const auto straight = state_bytes(m);
  // The stepper carries no state of its own under local damping: a fresh one continues alike.
  m.restore(mid);
  stepper st2;
  st2.do_steps(m, dt, 1000);
  CHECK(state_bytes(m) == straight);
  fdem::io::byte_reader r(w.bytes(), "memory");
  const auto read = fdem::io::get_state<fdem::plane_strain, double>(r);
  CHECK(r.done());
  m.restore(read);
  stepper st3;
  st3.do_steps(m, dt, 1000);
  CHECK(state_bytes(m) == straight);
}

TEST_CASE("a strength-reduction search with an anchor resumes from its checkpoint",
          "[reinforcement]") {
  const serial_threads serial;
  const std::string path = "test_reinforcement_fos.ckpt";
  std::remove(path.c_str());
  auto m = block_model();
  m.add_reinforcement(anchor({-0.8, blk_h}, pi / 4, blk_h / std::sin(pi / 4) + 0.2, 8e3));
  m.install_reinforcement(0);
  stepper st;
  fdem::fos_options o;
  o.tolerance = 0.02;
  o.relax.failure_distance = 0.1;
  o.checkpoint = path;
  const auto first = fdem::factor_of_safety(m, st, o);
  REQUIRE(first.found);
  // The model's state (its anchor's force included) is back as it was.
  CHECK(m.link_axial_force(0) == 8e3);
  // A finished search's file returns the same result; another anchor force is another model.
  const auto again = fdem::factor_of_safety(m, st, o);
  CHECK(again.fos == first.fos);
  CHECK(again.trials == first.trials);
  auto other = block_model();
  other.add_reinforcement(anchor({-0.8, blk_h}, pi / 4, blk_h / std::sin(pi / 4) + 0.2, 9e3));
  other.install_reinforcement(0);
  CHECK_THROWS_WITH(fdem::factor_of_safety(other, st, o), Contains("another model"));
  std::remove(path.c_str());
}

TEST_CASE("bad reinforcement elements are refused by name", "[reinforcement]") {
  auto install = [](const element2& e) {
    auto m = block_model();
    m.add_reinforcement(e);
    m.install_reinforcement(0);
  };
  const auto good = grouted_bolt(1e5, fdem::reinforcement_failure::yield);
  auto e = good;
  e.head = Eigen::Vector2d(5, 5);
  CHECK_THROWS_WITH(install(e), Contains("bolt: head (5, 5) is outside the rock"));
  e = good;
  e.head = Eigen::Vector2d(3, 0);
  e.direction = Eigen::Vector2d(0, -1);
  e.length = e.bonded_length = 0.5;
  CHECK_THROWS_WITH(install(e),
                    Contains("element bolt crosses no joint") && Contains("lies in block 0"));
  e = good;
  e.head = Eigen::Vector2d(-0.8, 0.5);
  e.direction = Eigen::Vector2d(1, 0);
  e.length = e.bonded_length = 3;
  CHECK_THROWS_WITH(install(e), Contains("element bolt leaves the rock at (1, 0.5)"));
  e = good;
  e.axial_capacity = 0;
  CHECK_THROWS_WITH(install(e), Contains("axial_capacity [N] = 0") && Contains("(element bolt)"));
  e = good;
  e.shear_stiffness = -1;
  CHECK_THROWS_WITH(install(e), Contains("shear_stiffness [N/m] = -1"));
  e = good;
  e.bonded_length = 2.5;
  CHECK_THROWS_WITH(install(e),
                    Contains("bonded_length [m] = 2.5") && Contains("must not exceed the length"));
  e = good;
  e.pretension = 10;
  CHECK_THROWS_WITH(install(e), Contains("needs a free length"));
  // All or nothing: a bad element leaves none installed.
  auto m = block_model();
  m.add_reinforcement(good);
  auto off = good;
  off.name = "off";
  off.head = Eigen::Vector2d(5, 5);
  m.add_reinforcement(off);
  CHECK_THROWS_WITH(m.install_reinforcement(0), Contains("element off: head"));
  CHECK(m.num_links() == 0);
  CHECK(!m.reinforcement_installed(0));
}

TEST_CASE("a pattern: 4 rows of 6 m bolts at 2 m down the wedge's face", "[reinforcement]") {
  const serial_threads serial;
  auto m = wedge_model();
  fdem::reinforcement_pattern p;
  p.name = "face bolts";
  p.element = grouted_bolt(250e3, fdem::reinforcement_failure::yield);
  p.element.length = p.element.bonded_length = 6.0;
  p.element.spacing = 2.0;
  p.face_top = Eigen::Vector2d(wdg_h / std::tan(wdg_face), wdg_h);
  p.face_toe = Eigen::Vector2d(0, 0);
  p.rows = 4;
  p.first_row = 1.0;
  p.row_spacing = 2.0;
  p.plunge = 15 * pi / 180;
  const auto rows = fdem::expand_pattern(p, m);
  REQUIRE(rows.size() == 4);
  const Eigen::Vector2d down = (p.face_toe - p.face_top).normalized();
  for (int k = 0; k < 4; ++k) {
    const auto& e = rows[static_cast<std::size_t>(k)];
    CHECK(e.name == "face bolts row " + std::to_string(k + 1));
    CHECK((e.head - (p.face_top + (1.0 + 2.0 * k) * down)).norm() < 1e-12);
    CHECK(e.direction.x() > 0); // into the rock, behind the face (+y here)
    CHECK(std::atan2(-e.direction.y(), e.direction.x()) == Approx(p.plunge).epsilon(1e-12));
    m.add_reinforcement(e);
  }
  REQUIRE(m.install_reinforcement(0) == 4);
  REQUIRE(m.num_links() == 4); // each row crosses the sliding plane once
  // The bare wedge slides (F = 0.88); the rows hold it.
  const auto r = relax_block(m);
  INFO(r.reason);
  CHECK(r.verdict == fdem::verdict::stable);
  for (int l = 0; l < 4; ++l)
    CHECK(!(m.link_flags(l) & fdem::link_yielding));

  auto off = p;
  off.rows = 7; // the 7th row would be 13 m down an 11.5 m face
  CHECK_THROWS_WITH(fdem::expand_pattern(off, m), Contains("pattern rows = 7") &&
                                                      Contains("run off the face") &&
                                                      Contains("(pattern face bolts)"));
  auto air = p;
  air.face_top = Eigen::Vector2d(-10, 20);
  air.face_toe = Eigen::Vector2d(-12, 12);
  CHECK_THROWS_WITH(fdem::expand_pattern(air, m), Contains("no rock behind it"));
}

TEST_CASE("design: the smallest anchor force for F = 1.5 against the LEM's", "[reinforcement]") {
  const serial_threads serial;
  const double W = density * g * blk_b * blk_h, theta = pi / 4;
  auto m = block_model();
  m.add_reinforcement(anchor({-0.8, blk_h}, theta, blk_h / std::sin(theta) + 0.2, 2e3));
  m.install_reinforcement(0);
  stepper st;
  fdem::design_options o;
  o.target = 1.5;
  o.tolerance = 0.01;
  o.fos.tolerance = 0.005;
  o.fos.relax.failure_distance = 0.1;
  const auto r = fdem::smallest_reinforcement(m, st, m.save(), o);
  const double want = lem_force_for(1.5, W, blk_psi, blk_b, blk_c, blk_phi, theta);
  INFO(r.reason << "; " << r.trials.size() << " trials, force " << r.force << " N/m, F " << r.fos
                << ", LEM force " << want);
  REQUIRE(r.found);
  // F within 0.01 above the target, the force within 3 % of the LEM's: near F = 1.5 here dF/dT
  // is 7e-5 per N/m (T = 12.3 kN/m), so 0.01 in F is 1.2 % in T; the strength reduction's
  // bracket (0.005, test above: within 0.3 % of the LEM) adds the rest.
  CHECK(r.fos >= 1.5);
  CHECK(r.fos <= 1.5 + 0.01 + 0.005);
  CHECK(std::abs(r.force / want - 1) < 0.03);
  CHECK(m.reinforcement(0).axial_capacity == 2e3); // the model is untouched
}

TEST_CASE("3D: an anchored block on a plane against the LEM with T", "[reinforcement]") {
  const serial_threads serial;
  using model3 = fdem::model<fdem::space_3d>;
  // The 2 x 1 block, 1 m along x, on its base; the anchor in the y-z plane at theta 45 deg.
  model3 m(block_on_base_3d(blk_b, blk_h, 1.0), {joint(blk_phi, blk_c, blk_c)}, density);
  m.fix(0);
  m.set_gravity(tilted_gravity(blk_psi));
  const double theta = pi / 4, W = density * g * blk_b * blk_h;
  const double T = lem_force_for(1.3, W, blk_psi, blk_b, blk_c, blk_phi, theta);
  fdem::reinforcement_element<fdem::space_3d> e;
  e.name = "anchor";
  e.head = Eigen::Vector3d(0, -0.8, blk_h);
  e.direction = Eigen::Vector3d(0, std::cos(theta), -std::sin(theta));
  e.bonded_length = 0.5;
  e.length = blk_h / std::sin(theta) + 0.2 + e.bonded_length;
  e.axial_stiffness = 1e6;
  e.axial_capacity = e.pretension = T; // one anchor on the 1 m block: T per metre
  e.shear_stiffness = 1e6;
  e.shear_capacity = 1e9;
  m.add_reinforcement(e);
  REQUIRE(m.install_reinforcement(0) == 1);
  REQUIRE(m.num_links() == 1);
  CHECK(m.link_type(0) == fdem::link_kind::tendon);
  stepper st;
  fdem::fos_options o;
  o.tolerance = 0.005;
  o.relax.failure_distance = 0.1;
  const auto r = fdem::factor_of_safety(m, st, o);
  INFO("DEM F " << r.fos << ", LEM 1.3; " << r.reason);
  REQUIRE(r.found);
  CHECK(std::abs(r.fos / 1.3 - 1) < 0.02); // the tolerance of the 2D cases above
}
