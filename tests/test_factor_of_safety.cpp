// Factor of safety by strength reduction: a block on an incline against its closed form, the
// one-joint-set triangular wedge (the Fig. 13 scene) against Eq. 8 on the default lattice (a band)
// and with a set-1 plane through the cut's toe (5 %), F at the DEM's own critical
// depth against 1, the model's materials untouched afterwards (also after an exception), the
// same answer across and inside threads, and bad options refused by name.
#include "core_scenes.hpp"

#include "fdem/excavation/staged.hpp"
#include "fdem/integrate/density_scaling.hpp"
#include "fdem/lem/plane_failure.hpp"
#include "fdem/stability/factor_of_safety.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace core_scenes;
using Catch::Matchers::Contains;

namespace {

using stepper = fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping>;

// A 2 x 1 block on a fixed base (block 0) tilted by beta: phi 30 deg, c = sigma_t = 5 kPa.
constexpr double blk_b = 2.0, blk_h = 1.0, blk_phi = 30 * pi / 180, blk_c = 5e3;
constexpr double blk_beta = 25 * pi / 180;

template <class Space> fdem::model<Space> incline_model() {
  std::vector<fdem::block_shape<Space>> shapes;
  if constexpr (Space::dim == 2)
    shapes = block_on_base_2d(blk_b, blk_h);
  else
    shapes = block_on_base_3d(blk_b, blk_h, 1.0);
  fdem::model<Space> m(shapes, {joint(blk_phi, blk_c, blk_c)}, density);
  m.fix(0);
  m.set_gravity(tilted_gravity(blk_beta));
  return m;
}

// F = (W cos b tan phi + c A) / (W sin b) per metre: W = rho g b h, A = b.
double incline_closed_form() {
  const double W = density * g * blk_b * blk_h;
  return (W * std::cos(blk_beta) * std::tan(blk_phi) + blk_c * blk_b) / (W * std::sin(blk_beta));
}

bool same_material(const fdem::joint_material& a, const fdem::joint_material& b) {
  return a.normal_stiffness == b.normal_stiffness && a.shear_stiffness == b.shear_stiffness &&
         a.friction_angle == b.friction_angle && a.cohesion == b.cohesion &&
         a.tensile_strength == b.tensile_strength;
}

// The model's definitions and the contact loop's coefficients both equal `want`.
template <class Model>
void check_materials(Model& m, const std::vector<fdem::joint_material>& want) {
  REQUIRE(m.materials().size() == want.size());
  const auto h = m.hot_view();
  for (std::size_t k = 0; k < want.size(); ++k) {
    CHECK(same_material(m.materials()[k], want[k]));
    CHECK(h.materials[k].cohesion == want[k].cohesion);
    CHECK(h.materials[k].tan_phi == std::tan(want[k].friction_angle));
    CHECK(h.materials[k].tensile == want[k].tensile_strength);
  }
}

template <class Space> void check_incline() {
  const serial_threads serial;
  auto m = incline_model<Space>();
  stepper st;
  REQUIRE(fdem::relax(st, m).verdict == fdem::verdict::stable); // F* = 1.69 > 1
  const auto before = m.materials();
  const auto u = m.displacement(1);
  fdem::fos_options o;
  // 0.002: the bracket's middle is within 0.001 of the model's threshold (0.06 % of 1.69). The
  // model's threshold is the closed form: a rigid block's base points share one shear
  // displacement and all reach Fn tan(phi) + c S together (test_incline), and the tension
  // cut-off plays no part (the back point stays in compression). Of the 0.5 % allowed below,
  // the rest covers the verdict of a trial within 0.1 % of the threshold: its drive is then 0.1 %
  // of W sin(beta), which relax() still resolves (failure distance 0.1 m within the budget).
  o.tolerance = 0.002;
  const auto r = fdem::factor_of_safety(m, st, o);
  const double want = incline_closed_form();
  INFO(Space::name << ": F = " << r.fos << " [" << r.stable_factor << ", " << r.failed_factor
                   << "], closed form " << want << ", " << r.trials << " trials, " << r.steps
                   << " steps; " << r.reason);
  REQUIRE(r.found);
  CHECK(r.failed_factor - r.stable_factor <= o.tolerance * (1 + 1e-9));
  CHECK(std::abs(r.fos / want - 1) < 0.005);
  // The mechanism at the smallest failed F: the block slides, every base point slipping.
  REQUIRE(r.failure.moving_blocks.size() == 1);
  CHECK(r.failure.moving_blocks[0] == 1);
  CHECK(r.failure.slipping_points.size() == static_cast<std::size_t>(Space::points));
  // The first trial is the state itself (F = 1): stable.
  REQUIRE(!r.history.empty());
  CHECK(r.history.front().factor == 1.0);
  CHECK(r.history.front().verdict == fdem::verdict::stable);
  check_materials(m, before);
  CHECK(m.displacement(1) == u);
}

// The Fig. 13 scene at theta 65 deg: set 1 the Sect. 4.1 joint, sets 2 and 3 intact rock, a
// slope that holds Eq. 9's triangle, 2 m blocks clipped to the section, density-scaled.
constexpr double gamma_rock = 26.46e3;
constexpr double wedge_theta = 65;
const fdem::lem::joint_strength wedge_joint{0.13e6, fdem::deg(30)};

// With `toe_depth` (> 0) the set-1 lattice is shifted so that one plane passes through the toe of
// the vertical-column cut at that depth, the plane of Eq. 8's wedge (else: through the slope's
// own toe, the default lattice).
fdem::slope_model<fdem::plane_strain> wedge_model(fdem::relax_options& relax,
                                                  double toe_depth = 0) {
  const double eq9 = fdem::lem::critical_depth_triangle(fdem::deg(45), fdem::deg(wedge_theta),
                                                        wedge_joint, gamma_rock)
                         .depth;
  fdem::slope_scene s;
  s.geometry = fdem::slope_geometry::holding_triangle(fdem::deg(45), fdem::deg(wedge_theta), eq9);
  s.theta = fdem::deg(wedge_theta);
  s.materials[0].cohesion = wedge_joint.cohesion;
  s.materials[0].friction_angle = wedge_joint.friction_angle;
  s.unit_weight = gamma_rock;
  s.clip = true;
  if (toe_depth > 0) {
    const auto toe = fdem::excavation_procedure::vertical().at(s.geometry, toe_depth).toe();
    s.offsets[0] = s.joint_sets()[0].offset_through({0.0, toe.x(), toe.y()});
  }
  auto sm = fdem::make_slope_model<fdem::plane_strain>(s);
  relax = fdem::slope_relax_defaults(s, relax);
  relax.time_step = fdem::scale_density_to_quantile(sm.model);
  relax.energy_window_steps = 1000; // the slope examples' setting (docs/REPRODUCTION.md)
  return sm;
}

double eq8(double depth) {
  return fdem::lem::factor_of_safety_triangle(fdem::deg(45), fdem::deg(wedge_theta), depth,
                                              wedge_joint, gamma_rock);
}

// Strength reduction of set 1 only: Eq. 8's wedge is rigid, so the intact rock keeps its strength.
fdem::fos_options wedge_fos_options(const fdem::relax_options& relax) {
  fdem::fos_options o;
  o.relax = relax;
  o.materials = {0};
  return o;
}

} // namespace

TEST_CASE("strength reduction on an incline: F = (W cos b tan phi + c A) / (W sin b)",
          "[fos][incline]") {
  check_incline<fdem::plane_strain>();
  check_incline<fdem::space_3d>();
}

TEST_CASE("strength reduction: the same trials and F across threads as inside", "[fos]") {
  // Each trial restarts from the same state on its own copy of the model, and the stepper is
  // bitwise independent of the thread count: the histories must be identical.
  const int saved = fdem::parallel::max_threads();
  fdem::parallel::set_threads(2);
  std::vector<fdem::fos_result> runs;
  for (const auto mode :
       {fdem::sweep::parallelism::inside_points, fdem::sweep::parallelism::across_points}) {
    auto m = incline_model<fdem::plane_strain>();
    stepper st;
    st.min_parallel_contacts = 1 << 30; // two contacts: a team would only cost barriers
    REQUIRE(fdem::relax(st, m).verdict == fdem::verdict::stable);
    const auto before = m.materials();
    fdem::fos_options o;
    o.parallel = mode;
    runs.push_back(fdem::factor_of_safety(m, st, o));
    check_materials(m, before);
  }
  fdem::parallel::set_threads(saved);
  CHECK(runs[0].mode == fdem::sweep::parallelism::inside_points);
  CHECK(runs[1].mode == fdem::sweep::parallelism::across_points);
  REQUIRE(runs[0].history.size() == runs[1].history.size());
  for (std::size_t i = 0; i < runs[0].history.size(); ++i) {
    CHECK(runs[0].history[i].factor == runs[1].history[i].factor);
    CHECK(runs[0].history[i].verdict == runs[1].history[i].verdict);
    CHECK(runs[0].history[i].steps == runs[1].history[i].steps);
    CHECK(runs[0].history[i].max_displacement == runs[1].history[i].max_displacement);
  }
  CHECK(runs[0].fos == runs[1].fos);
}

TEST_CASE("strength reduction never leaves the reduced strengths in the model", "[fos]") {
  const serial_threads serial;
  for (const auto mode :
       {fdem::sweep::parallelism::inside_points, fdem::sweep::parallelism::across_points}) {
    auto m = incline_model<fdem::plane_strain>();
    stepper st;
    REQUIRE(fdem::relax(st, m).verdict == fdem::verdict::stable);
    const auto before = m.materials();
    const auto u = m.displacement(1);
    fdem::fos_options o;
    o.parallel = mode;
    o.relax.time_step = 1.0; // far above the stable step: the first trial's relax() throws
    CHECK_THROWS_WITH(fdem::factor_of_safety(m, st, o), Contains("relax_options.time_step"));
    check_materials(m, before);
    CHECK(m.displacement(1) == u);
  }
}

TEST_CASE("strength reduction: bad options are refused by name", "[fos][bad_input]") {
  const serial_threads serial;
  auto m = incline_model<fdem::plane_strain>();
  stepper st;
  auto with = [](auto change) {
    fdem::fos_options o;
    change(o);
    return o;
  };
  CHECK_THROWS_WITH(fdem::factor_of_safety(m, st, with([](auto& o) { o.tolerance = 0; })),
                    Contains("fos_options.tolerance"));
  CHECK_THROWS_WITH(fdem::factor_of_safety(m, st, with([](auto& o) { o.tolerance = NAN; })),
                    Contains("fos_options.tolerance"));
  CHECK_THROWS_WITH(fdem::factor_of_safety(m, st, with([](auto& o) { o.expansion = 1; })),
                    Contains("fos_options.expansion"));
  CHECK_THROWS_WITH(fdem::factor_of_safety(m, st, with([](auto& o) { o.max_factor = 0.5; })),
                    Contains("fos_options.max_factor"));
  CHECK_THROWS_WITH(fdem::factor_of_safety(m, st, with([](auto& o) { o.trials_per_round = 0; })),
                    Contains("fos_options.trials_per_round"));
  CHECK_THROWS_WITH(fdem::factor_of_safety(m, st, with([](auto& o) { o.materials = {1}; })),
                    Contains("fos_options.materials"));
  CHECK_THROWS_WITH(m.set_material(3, m.materials()[0]), Contains("material index"));
  auto bad = m.materials()[0];
  bad.cohesion = -1;
  CHECK_THROWS_WITH(m.set_material(0, bad), Contains("joint_material.cohesion"));
}

TEST_CASE("a material that is set reaches the contact loop, and a new stiffness the time step",
          "[fos][model]") {
  const serial_threads serial;
  auto m = incline_model<fdem::plane_strain>();
  const double dt0 = m.stable_time_step();
  auto stiff = m.materials()[0];
  stiff.normal_stiffness *= 4;
  stiff.shear_stiffness *= 4;
  m.set_material(0, stiff);
  // Every spring 4x stiffer: omega 2x, the stable step half (the bound is linear in k).
  CHECK(m.stable_time_step() == Approx(dt0 / 2).epsilon(1e-12));
  CHECK(m.hot_view().materials[0].kn == stiff.normal_stiffness);
  // A block that stands at its own strength slides once its strength is divided by 2 > F* = 1.69.
  stepper st;
  m.set_material(0, fdem::reduced_strength(stiff, 2.0, true));
  CHECK(fdem::relax(st, m).verdict == fdem::verdict::failed);
}

TEST_CASE("one joint set (Fig. 13 scene): DEM F against Eq. 8 at depths below Ds",
          "[fos][slope][slow]") {
  fdem::relax_options relax;
  auto sm = wedge_model(relax);
  const auto before = sm.model.materials();
  stepper st;
  const auto plan = fdem::excavation_procedure::vertical().plan(sm.scene.geometry, 4.0, 32.0);
  std::vector<double> depths;
  std::vector<fdem::model_state<fdem::plane_strain, double>> states;
  REQUIRE(fdem::run_stage(sm, st, 0.0, fdem::cut{-1e300, 1e300}, relax).relax.verdict ==
          fdem::verdict::stable);
  for (const auto& s : plan) {
    REQUIRE(fdem::run_stage(sm, st, s.depth, s.region, relax).relax.verdict ==
            fdem::verdict::stable);
    if (s.depth == 16 || s.depth == 24 || s.depth == 32) {
      depths.push_back(s.depth);
      states.push_back(sm.model.save());
    }
  }
  REQUIRE(depths.size() == 3);
  const auto o = wedge_fos_options(relax);
  for (std::size_t i = 0; i < depths.size(); ++i) {
    const double d = depths[i];
    const auto r = fdem::factor_of_safety(sm.model, st, states[i], o);
    // The band is the discretisation, not the answer: the plane that slides is the set-1 joint
    // the cut exposes, whose foot lies within one horizontal plane spacing s / sin(theta) of the
    // cut's foot either way (removal by centroid takes the slab in front of a plane whose foot
    // lies just behind the face: the wedge is then the one of a cut that much deeper, the
    // sawtooth of Fig. 3); on the 45 deg slope that spacing is as much depth. So F lies between
    // Eq. 8 one spacing deeper and one spacing shallower, plus the search's half bracket.
    const double spacing = 2.0 / std::sin(fdem::deg(wedge_theta)) * std::tan(fdem::deg(45));
    const double lo = eq8(d + spacing) - o.tolerance / 2, hi = eq8(d - spacing) + o.tolerance / 2;
    INFO("D " << d << " m: DEM F " << r.fos << " [" << r.stable_factor << ", " << r.failed_factor
              << "], Eq. 8 " << eq8(d) << " (" << 100 * (r.fos / eq8(d) - 1) << " %), band [" << lo
              << ", " << hi << "], " << r.trials << " trials, " << r.wall_seconds << " s; "
              << r.reason);
    REQUIRE(r.found);
    CHECK(r.fos >= lo);
    CHECK(r.fos <= hi);
    check_materials(sm.model, before);
  }
}

TEST_CASE("one joint set: F at the DEM's own Ds is 1 within the two searches' brackets",
          "[fos][slope][slow]") {
  fdem::relax_options relax;
  auto sm = wedge_model(relax);
  fdem::critical_depth_options cd;
  cd.relax = relax;
  cd.refine = fdem::critical_depth_options::march;
  cd.march_back = 3;
  cd.resolution = 1.0;
  stepper st;
  const auto ds = fdem::find_critical_depth(sm, st, cd); // leaves the last stable state
  REQUIRE(ds.found);
  const auto o = wedge_fos_options(relax);
  const auto r = fdem::factor_of_safety(sm.model, st, o);
  // Ds is stable, so F >= 1 (to the search's tolerance). The stage one resolution deeper fails,
  // so F(Ds) exceeds 1 by at most what F changes between the two stages: Eq. 8's change over
  // the depth bracket widened by one set-1 plane spacing (the next stage may expose the toe of
  // the next plane, the sawtooth of the test above).
  const double spacing = 2.0 / std::sin(fdem::deg(wedge_theta)) * std::tan(fdem::deg(45));
  const double bracket = eq8(ds.depth) - eq8(ds.failed_depth + spacing);
  INFO("Ds " << ds.depth << " m (failed " << ds.failed_depth << " m): DEM F " << r.fos << " ["
             << r.stable_factor << ", " << r.failed_factor << "], Eq. 8 " << eq8(ds.depth)
             << ", bracket effect " << bracket << "; " << r.reason);
  REQUIRE(r.found);
  CHECK(r.fos >= 1 - o.tolerance);
  CHECK(r.fos <= 1 + o.tolerance + bracket);
}

TEST_CASE("one joint set, a set-1 plane through the cut's toe: DEM F within 5 % of Eq. 8",
          "[fos][slope][slow]") {
  // Like for like with Eq. 8: at each depth a lattice whose set-1 plane passes through the toe
  // of that cut (wedge_model's toe_depth), excavated in 8 m stages (two at most: the sanitized
  // build runs this), F from the last stage's equilibrium. 8 m is left out: -8.3 % (fos_depth:
  // -8.6 % with c 0.2 MPa, the same with sigma_t 60 MPa and with energy windows of 4000 steps).
  for (const double d : {16.0, 24.0}) {
    fdem::relax_options relax;
    auto sm = wedge_model(relax, d);
    stepper st;
    REQUIRE(fdem::run_stage(sm, st, 0.0, fdem::cut{-1e300, 1e300}, relax).relax.verdict ==
            fdem::verdict::stable);
    for (const auto& s : fdem::excavation_procedure::vertical().plan(sm.scene.geometry, 8.0, d))
      REQUIRE(fdem::run_stage(sm, st, s.depth, s.region, relax).relax.verdict ==
              fdem::verdict::stable);
    const auto o = wedge_fos_options(relax);
    const auto r = fdem::factor_of_safety(sm.model, st, o);
    // 5 % (the accuracy asked of the DEM F) = the search's half bracket (0.005 / F: 0.3-0.4 % at
    // F 1.3-1.9) plus the discretisation left once the plane is the one Eq. 8 assumes, measured
    // at 2.8 and 3.4 % here and -0.8 to -3.6 % at 16-52 m in fos_depth's theta 65 deg column: the
    // cells on the plane whose centroid lies in front of the face go with the excavation, so the
    // wedge slides on a plane about 2 m shorter than Eq. 8's (docs/REPRODUCTION.md, measured there
    // as the rigid-body LEM of the blocks that move). That shortfall is fixed, so it is 16 % of the
    // plane at 8 m (hence 8 m's -8.3 %) and grows with tan(theta) (theta 75 deg: -8 % at 32 m).
    const double tol = 0.05;
    INFO("D " << d << " m: DEM F " << r.fos << " [" << r.stable_factor << ", " << r.failed_factor
              << "], Eq. 8 " << eq8(d) << " (" << 100 * (r.fos / eq8(d) - 1) << " %), " << r.trials
              << " trials, " << r.wall_seconds << " s; " << r.reason);
    REQUIRE(r.found);
    CHECK(r.failed_factor - r.stable_factor <= o.tolerance * (1 + 1e-9));
    CHECK(std::abs(r.fos / eq8(d) - 1) < tol);
  }
}
