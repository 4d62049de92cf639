// The unexcavated state (fdem/integrate/initial_state.hpp): flat ground cut by a vertical face
// lowered 1 m a stage, one joint set dipping out of the face with no tensile strength. Relaxed
// with the joints elastic first, the start breaks only points the static field puts in tension
// (gravity at once breaks most of the set), and the critical depth is the closed form's for the
// lowest daylighting plane; the same with a vertical tension-crack set, and in 3D.
#include "fdem/excavation/scene_search.hpp"
#include "fdem/lem/plane_failure.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using fdem::deg;
using fdem::initial_state;

namespace {

constexpr double gamma_rock = 26.46e3; // [N/m^3]
constexpr double height = 10.0;        // [m] the ground's top; the base is z = 0
constexpr double width = 14.0;         // [m]
constexpr double face_y = 6.0;         // [m] the cut's vertical face
constexpr double theta_deg = 50.0;     // dip of the daylighting set
constexpr double phi_deg = 30.0;       // its friction angle
constexpr double cohesion = 15e3;      // [Pa]: h = 4.46 m (Eq. 9 with a vertical face)
constexpr double joint_spacing = 2.0;  // [m] normal spacing of the daylighting planes
constexpr double exit_depth = 5.5;     // [m] one plane exits the face this far below the top
constexpr int stages = 7;              // 1 m each

/// The cut's scene: the daylighting set (c 25 kPa, phi 30 deg, sigma_t 0), a vertical set every
/// 3 m (intact rock, or a tension-crack joint: c 0, sigma_t 0) and a flat intact set every 1 m
/// (the stages' step, so that each stage removes whole layers). In 3D a slab 2 m along x
/// between rollers.
fdem::scene cut_scene(initial_state::method_type method, bool cracks, bool three_d = false) {
  fdem::scene s;
  s.name = "vertical_cut";
  s.section = {{0, 0}, {width, 0}, {width, height}, {0, height}};
  s.unit_weight = gamma_rock;
  s.dimension = three_d ? fdem::dimension_choice::three_d : fdem::dimension_choice::plane_strain;
  s.length_x = 2.0;
  fdem::scene_joint_set day;
  day.name = "daylighting";
  day.dip = deg(theta_deg);
  day.dip_direction = deg(270); // toward -y: out of the face
  day.spacing = joint_spacing;
  day.material.cohesion = cohesion;
  day.material.friction_angle = deg(phi_deg);
  day.material.tensile_strength = 0;
  // n = (0, -sin theta, cos theta); the plane through the face at exit_depth below the top.
  day.offset = -std::sin(day.dip) * face_y + std::cos(day.dip) * (height - exit_depth);
  fdem::scene_joint_set vertical;
  vertical.name = cracks ? "tension_cracks" : "vertical";
  vertical.dip = deg(90);
  vertical.dip_direction = deg(90);
  vertical.spacing = 3.0;
  vertical.offset = 0.0; // planes at y = 0, 3, 6 (the face), ...
  vertical.material = fdem::paper_intact_rock();
  if (cracks) {
    vertical.material = fdem::paper_joint();
    vertical.material.cohesion = 0;
    vertical.material.tensile_strength = 0;
  }
  fdem::scene_joint_set flat;
  flat.name = "flat";
  flat.dip = 0;
  flat.spacing = 1.0;
  flat.offset = 0.0;
  flat.material = fdem::paper_intact_rock();
  s.sets = {day, vertical, flat};
  // Rollers at the front and back: the sides hold the mass laterally but let it settle. Fixed
  // sides (every DOF) hold the blocks touching them up while the rest settles, and the mass
  // hanging on them pulls the daylighting joints apart: a static tension of the boundary, not
  // of the ground (docs/MODEL_CHOICES.md measures it).
  s.boundaries.front = fdem::boundary_kind::roller;
  s.boundaries.back = fdem::boundary_kind::roller;
  s.excavation.kind = fdem::excavation_spec::polygons;
  for (int k = 1; k <= stages; ++k) {
    const double floor = height - k;
    s.excavation.stage_polygons.push_back(
        {{0, floor}, {face_y, floor}, {face_y, height}, {0, height}});
    s.excavation.stage_depths.push_back(k);
  }
  s.solver.start.method = method;
  return s;
}

/// Depths below the top at which the daylighting planes exit the face, in (0, height).
std::vector<double> exit_depths() {
  const double dz = joint_spacing / std::cos(deg(theta_deg)); // plane to plane along the face
  std::vector<double> out;
  for (double e = exit_depth - std::floor(exit_depth / dz) * dz; e < height; e += dz)
    out.push_back(e);
  return out;
}

/// Factor of safety of the block above a plane that exits the face `e` below the top, cut off
/// `b` behind the face by a vertical crack of no strength (b >= e / tan theta: no crack, the
/// whole triangle): (c L + W cos theta tan phi) / (W sin theta), W = gamma x area.
double plane_fos(double e, double b) {
  const double t = deg(theta_deg);
  b = std::min(b, e / std::tan(t));
  const double area = b * (e - 0.5 * b * std::tan(t)); // trapezoid: heights e and e - b tan theta
  const double w = gamma_rock * area, l = b / std::cos(t);
  return (cohesion * l + w * std::cos(t) * std::tan(deg(phi_deg))) / (w * std::sin(t));
}

/// The critical depth the closed form gives for these stages: the plane of the first exit
/// depth e whose block has F < 1 fails at the first stage whose floor is below e (the floor at
/// e itself leaves the plane's toe buried); Ds is the stage before. `cracks`: the cracks every
/// 3 m behind the face bound the block too.
double closed_form_ds(bool cracks) {
  for (const double e : exit_depths()) {
    double f = plane_fos(e, 1e9);
    if (cracks)
      for (double b = 3.0; b < e / std::tan(deg(theta_deg)); b += 3.0)
        f = std::min(f, plane_fos(e, b));
    if (f < 1) return std::floor(e); // stage floor(e) + 1 is the first below the exit
  }
  return stages;
}

/// The lump points in tension (opening) at the elastic equilibrium of `s`'s unexcavated
/// model: the same relaxation relax_initial_state's elastic phase runs, by contact and point.
template <class Space> std::vector<char> static_tension(const fdem::scene& s) {
  auto p = fdem::prepare_scene<Space>(s);
  auto st = fdem::scene_stepper<fdem::mohr_coulomb_law, fdem::local_damping>(s);
  auto& m = p.sm.model;
  const auto materials = m.materials();
  for (std::size_t k = 0; k < materials.size(); ++k)
    m.set_material(static_cast<int>(k), fdem::detail::out_of_reach(materials[k]));
  m.begin_stage();
  const auto r = fdem::relax(st, m, fdem::slope_relax_defaults(p.sm.scene, p.relax));
  REQUIRE(r.verdict == fdem::verdict::stable);
  std::vector<char> tension(static_cast<std::size_t>(m.num_contacts()) * Space::points, 0);
  for (int c : m.active_contacts())
    for (int k = 0; k < Space::points; ++k)
      tension[static_cast<std::size_t>(c) * Space::points + static_cast<std::size_t>(k)] =
          m.normal_opening(c, k) > 0;
  return tension;
}

struct start_outcome {
  int points = 0, broken = 0, broken_in_compression = 0;
};

/// Stage 0 of `s` and its set-0 points: how many broke, and how many of those were in
/// compression at the elastic equilibrium (`tension` from static_tension).
template <class Space>
start_outcome start_of(const fdem::scene& s, const std::vector<char>& tension) {
  auto p = fdem::prepare_scene<Space>(s);
  auto st = fdem::scene_stepper<fdem::mohr_coulomb_law, fdem::local_damping>(s);
  const auto r0 = fdem::run_start(p.sm, st, p.relax, s.solver.start);
  REQUIRE(r0.relax.verdict == fdem::verdict::stable);
  const auto& m = p.sm.model;
  start_outcome out;
  out.points = r0.point_states[0].points;
  out.broken = r0.point_states[0].broken;
  for (int c : m.active_contacts())
    if (m.contact_material(c) == 0)
      for (int k = 0; k < Space::points; ++k)
        if ((m.point_flags(c, k) & fdem::point_broken) &&
            !tension[static_cast<std::size_t>(c) * Space::points + static_cast<std::size_t>(k)])
          ++out.broken_in_compression;
  return out;
}

template <class Space> void check_start(bool cracks) {
  const auto elastic = cut_scene(initial_state::elastic_first, cracks, Space::dim == 3);
  const auto tension = static_tension<Space>(elastic);
  const auto calm = start_of<Space>(elastic, tension);
  const auto sudden =
      start_of<Space>(cut_scene(initial_state::sudden, cracks, Space::dim == 3), tension);
  const long in_tension = std::count(tension.begin(), tension.end(), 1);
  INFO("points in static tension " << in_tension << " (every set)");
  INFO("set-0 points " << calm.points << ": broken " << calm.broken << " (elastic first), "
                       << sudden.broken << " (sudden gravity, " << sudden.broken_in_compression
                       << " of them in static compression)");
  REQUIRE(calm.points > 0);
  // Exact: with the joints elastic first, a point breaks only under the static field's tension.
  CHECK(calm.broken_in_compression == 0);
  // The contrast: gravity at once tears points that the static field compresses; a quarter of
  // the set is far below what it does (most of the set, measured) and far above the none that
  // the elastic start breaks there.
  CHECK(sudden.broken_in_compression > calm.points / 4);
}

template <class Space> void check_critical_depth(bool cracks) {
  const auto s = cut_scene(initial_state::elastic_first, cracks, Space::dim == 3);
  auto p = fdem::prepare_scene<Space>(s);
  auto st = fdem::scene_stepper<fdem::mohr_coulomb_law, fdem::local_damping>(s);
  const auto r = fdem::critical_depth(p, st);
  const double expected = closed_form_ds(cracks);
  INFO("DEM Ds " << r.depth << " m (" << r.reason << "), closed form " << expected << " m");
  REQUIRE(r.found);
  // Within one stage (1 m): the DEM block is the closed form's rigid block, but the stages
  // unload the face at once (a dynamic step the closed form does not have) and the lump points'
  // contact areas follow the blocks the flat and vertical sets cut, not the ideal plane.
  CHECK(std::abs(r.depth - expected) <= 1.0 + 1e-9);
}

} // namespace

TEST_CASE("closed form of the cut: the lowest daylighting plane's height and the stages") {
  // Eq. 9 with a vertical face: h = 2 c cos(phi) / (gamma cos(theta) sin(theta - phi)).
  const double h = 2 * cohesion * std::cos(deg(phi_deg)) /
                   (gamma_rock * std::cos(deg(theta_deg)) * std::sin(deg(theta_deg - phi_deg)));
  const auto eq9 =
      fdem::lem::critical_depth_triangle(deg(theta_deg), {cohesion, deg(phi_deg)}, gamma_rock);
  REQUIRE(eq9.exists);
  CHECK(eq9.depth == Approx(h).epsilon(1e-12)); // the same closed form, two ways
  CHECK(plane_fos(h, 1e9) == Approx(1.0).epsilon(1e-12));
  CHECK(h == Approx(4.46).margin(0.01));
  // Exits at 2.39, 5.5, 8.61 m: the 5.5 m plane is the first past h (F 0.90), exposed at stage 6
  // (floor 4 m above the base, under the exit at 4.5 m).
  CHECK(plane_fos(5.5 - 2 / std::cos(deg(theta_deg)), 1e9) == Approx(1.45).margin(0.005));
  CHECK(plane_fos(5.5, 1e9) == Approx(0.903).margin(0.005));
  CHECK(closed_form_ds(false) == 5.0);
  // A crack 3 m behind the face cuts a block off the 5.5 m plane with less cohesion to hold it
  // (F 0.79); the 2.39 m plane's triangle ends 2.0 m behind the face, before any crack. With
  // cracks too the first failure is the 5.5 m plane's.
  CHECK(plane_fos(5.5, 3.0) == Approx(0.795).margin(0.005));
  CHECK(closed_form_ds(true) == 5.0);
}

TEST_CASE("initial state: the elastic start breaks only points in static tension") {
  check_start<fdem::plane_strain>(false);
}

TEST_CASE("initial state: the same with a vertical tension-crack set") {
  check_start<fdem::plane_strain>(true);
}

TEST_CASE("initial state: the same in a 3D slab") { check_start<fdem::space_3d>(false); }

TEST_CASE("initial state: the cut's critical depth is the closed form's within one stage") {
  check_critical_depth<fdem::plane_strain>(false);
}

TEST_CASE("initial state: critical depth with a tension-crack set") {
  check_critical_depth<fdem::plane_strain>(true);
}

TEST_CASE("initial state: critical depth in a 3D slab") {
  check_critical_depth<fdem::space_3d>(false);
}

TEST_CASE("initial state: every method ends with the model's own materials and gravity") {
  for (const auto method :
       {initial_state::elastic_first, initial_state::ramped, initial_state::sudden}) {
    auto s = cut_scene(method, false);
    s.solver.start.ramp_steps = 400;
    auto p = fdem::prepare_scene<fdem::plane_strain>(s);
    auto st = fdem::scene_stepper<fdem::mohr_coulomb_law, fdem::local_damping>(s);
    const auto materials = p.sm.model.materials();
    const auto g = p.sm.model.gravity();
    const auto r0 = fdem::run_start(p.sm, st, p.relax, s.solver.start);
    CHECK(r0.relax.verdict == fdem::verdict::stable);
    for (std::size_t k = 0; k < materials.size(); ++k) {
      CHECK(p.sm.model.materials()[k].cohesion == materials[k].cohesion);
      CHECK(p.sm.model.materials()[k].tensile_strength == materials[k].tensile_strength);
    }
    CHECK(p.sm.model.gravity() == g);
    // The ramp's steps are counted in the stage's.
    if (method == initial_state::ramped) CHECK(r0.relax.steps > 400);
  }
}

TEST_CASE("initial state: bad settings are refused naming the setting") {
  initial_state bad;
  bad.ramp_steps = 0;
  REQUIRE_THROWS_WITH(bad.validate(), Catch::Contains("initial_state.ramp_steps"));
  auto s = cut_scene(initial_state::ramped, false);
  s.solver.start.ramp_steps = -5;
  REQUIRE_THROWS_WITH(fdem::validate(s), Catch::Contains("initial_state.ramp_steps") &&
                                             Catch::Contains("scene.solver"));
}
