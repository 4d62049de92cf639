// General scenes: the paper presets build bit for bit the models make_slope_model always built;
// the general cutter fills the section exactly (convex or benched, plane strain or 3D, any
// number of sets); persistence opens the stated fraction of a set's planes; boundary conditions
// by side; the automatic choice of plane strain; excavation on irregular profiles; bad scenes
// refused naming the field.
#include "scene_legacy.hpp"

#include "fdem/excavation/scene_search.hpp"
#include "fdem/integrate/dynamic_relaxation.hpp"
#include "fdem/io/checkpoint_file.hpp"
#include "fdem/scene/build.hpp"
#include "fdem/scene/presets.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

using namespace fdem;

namespace {

template <class Space> bool same_shape(const block_shape<Space>& a, const block_shape<Space>& b) {
  if constexpr (Space::dim == 2) {
    return a.outline == b.outline && a.edge_tag == b.edge_tag;
  } else {
    if (a.body.faces.size() != b.body.faces.size()) return false;
    for (std::size_t f = 0; f < a.body.faces.size(); ++f) {
      const auto& p = a.body.faces[f];
      const auto& q = b.body.faces[f];
      if (p.loop != q.loop || p.normal != q.normal || p.offset != q.offset || p.tag != q.tag)
        return false;
    }
    return true;
  }
}

bool same_material(const joint_material& a, const joint_material& b) {
  return a.normal_stiffness == b.normal_stiffness && a.shear_stiffness == b.shear_stiffness &&
         a.friction_angle == b.friction_angle && a.cohesion == b.cohesion &&
         a.tensile_strength == b.tensile_strength && a.name == b.name;
}

/// Every block, contact, lump point, material, constraint and mass equal with ==, and 100 steps
/// of the same stepper from both give the same state bit for bit (which also compares what the
/// accessors do not show: inverse masses and inertias, spring data).
template <class Space>
void require_same_model(model<Space>& a, model<Space>& b, const std::vector<Eigen::Vector2d>& ca,
                        const std::vector<Eigen::Vector2d>& cb) {
  REQUIRE(a.num_blocks() == b.num_blocks());
  REQUIRE(a.num_contacts() == b.num_contacts());
  REQUIRE(a.materials().size() == b.materials().size());
  for (std::size_t k = 0; k < a.materials().size(); ++k)
    REQUIRE(same_material(a.materials()[k], b.materials()[k]));
  REQUIRE(ca == cb);
  int differing = 0;
  for (int i = 0; i < a.num_blocks(); ++i)
    if (!same_shape(a.shape(i), b.shape(i)) || a.fixed_dofs(i) != b.fixed_dofs(i) ||
        a.real_mass(i) != b.real_mass(i) || a.measure(i) != b.measure(i) ||
        a.centroid(i) != b.centroid(i))
      ++differing;
  REQUIRE(differing == 0);
  for (int c = 0; c < a.num_contacts(); ++c) {
    bool same = a.contact_block_i(c) == b.contact_block_i(c) &&
                a.contact_block_j(c) == b.contact_block_j(c) &&
                a.contact_material(c) == b.contact_material(c) &&
                a.contact_normal(c) == b.contact_normal(c) &&
                a.contact_centroid(c) == b.contact_centroid(c);
    for (int k = 0; k < Space::points; ++k)
      same = same && a.point_position(c, k) == b.point_position(c, k) &&
             a.point_area(c, k) == b.point_area(c, k);
    if (!same) ++differing;
  }
  REQUIRE(differing == 0);
  REQUIRE(a.stable_time_step() == b.stable_time_step());
  dynamic_relaxation<> st;
  const double dt = a.stable_time_step();
  st.do_steps(a, dt, 100);
  st.do_steps(b, dt, 100);
  for (int i = 0; i < a.num_blocks(); ++i)
    if (a.displacement(i) != b.displacement(i) || a.rotation(i) != b.rotation(i)) ++differing;
  REQUIRE(differing == 0);
}

template <class Space> void require_preset_equals_legacy(const slope_scene& s) {
  auto old = legacy::make_slope_model<Space>(s);
  auto now = make_slope_model<Space>(s);
  require_same_model(old.model, now.model, old.section_centroid, now.section_centroid);
  auto direct = build_scene_model<Space>(to_scene(s));
  CHECK(direct.lattice);
  auto old2 = legacy::make_slope_model<Space>(s);
  require_same_model(old2.model, direct.model, old2.section_centroid, direct.section_centroid);
}

double total_measure(const model<plane_strain>& m) {
  double a = 0;
  for (int b = 0; b < m.num_blocks(); ++b)
    a += m.measure(b);
  return a;
}
double total_measure(const model<space_3d>& m) {
  double v = 0;
  for (int b = 0; b < m.num_blocks(); ++b)
    v += m.measure(b);
  return v;
}

/// A benched, non-convex section: toe (0, 4), two 8 m faces at 60 deg and a 3 m berm.
geometry::polygon benched_section() {
  const double r = 8 / std::tan(deg(60));
  return {{0, 0}, {30, 0}, {30, 20}, {2 * r + 3, 20}, {r + 3, 12}, {r, 12}, {0, 4}};
}

scene base_scene() {
  scene s;
  s.section = benched_section();
  s.length_x = 12;
  s.sets = {presets::joint_set_deg("a", 60, 270, 3.0, presets::joint(0.1)),
            presets::joint_set_deg("b", 30, 90, 2.5, presets::joint(0.1))};
  return s;
}

/// A coarse slope (5 m spacing, alpha 45, theta 65, one weak set) whose whole critical-depth
/// search (a march) runs in about a second.
presets::dem_settings coarse_settings() {
  presets::dem_settings d;
  d.spacing = 5;
  d.resolution = 2;
  return d;
}
slope_scene coarse_slope() {
  return presets::slope(slope_geometry::paper_fig2(deg(45)), 65, presets::joint(0.05, 25), 1,
                        coarse_settings());
}

template <class F> std::string error_of(F&& f) {
  try {
    f();
  } catch (const invalid_parameter& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST_CASE("Table 1 and Fig. 13 presets build the models make_slope_model always built",
          "[scene][preset]") {
  for (const double th : {60.0, 65.0, 70.0, 75.0}) {
    INFO("Table 1 theta " << th);
    const scene s = presets::table1(th);
    // The preset's slope is the table1 example's: its scene() at the holding-triangle slope.
    presets::dem_settings d;
    const auto j = presets::joint(0.2, 30, 0.6);
    const auto eq9 = lem::critical_depth_triangle(deg(45), deg(th), {j.cohesion, j.friction_angle},
                                                  presets::unit_weight);
    const auto sl =
        presets::slope(slope_geometry::holding_triangle(deg(45), deg(th), eq9.depth), th, j, 3, d);
    auto from_preset = build_scene_model<plane_strain>(s);
    auto old = legacy::make_slope_model<plane_strain>(sl);
    require_same_model(old.model, from_preset.model, old.section_centroid,
                       from_preset.section_centroid);
  }
  for (const double th : {50.0, 55.0, 60.0, 65.0, 70.0, 75.0, 80.0}) {
    INFO("Fig. 13 theta " << th);
    const auto j = presets::joint(0.13);
    const auto eq9 = lem::critical_depth_triangle(deg(45), deg(th), {j.cohesion, j.friction_angle},
                                                  presets::unit_weight);
    const auto sl = presets::slope(slope_geometry::holding_triangle(deg(45), deg(th), eq9.depth),
                                   th, j, 1, presets::dem_settings{});
    auto from_preset = build_scene_model<plane_strain>(presets::fig13(th));
    auto old = legacy::make_slope_model<plane_strain>(sl);
    require_same_model(old.model, from_preset.model, old.section_centroid,
                       from_preset.section_centroid);
  }
}

TEST_CASE("Slope scenes keep their models: clipped or not, plane strain and 3D, shifted planes",
          "[scene][preset]") {
  presets::dem_settings d;
  require_preset_equals_legacy<plane_strain>(
      presets::slope(slope_geometry::paper_fig2(deg(45)), 65, presets::joint(0.13), 1, d));
  d.clip = false;
  require_preset_equals_legacy<plane_strain>(
      presets::slope(slope_geometry::paper_fig2(deg(45)), 65, presets::joint(0.13), 1, d));
  d.clip = true;
  d.set1_shift = 0.3;
  require_preset_equals_legacy<plane_strain>(
      presets::slope(slope_geometry::paper_fig2(deg(40)), 55, presets::joint(0.2), 3, d));
  // 3D: a short slope (the Fig. 2 section, 8 m along x, 4 m spacing) keeps the test fast.
  presets::dem_settings d3;
  d3.spacing = 4;
  for (const bool clip : {true, false}) {
    d3.clip = clip;
    auto g = slope_geometry::paper_fig2(deg(45));
    g.length_x = 8;
    require_preset_equals_legacy<space_3d>(presets::slope(g, 65, presets::joint(0.13), 1, d3));
  }
}

TEST_CASE("The preset's scene-driven critical depth is the examples' search step for step",
          "[scene][preset]") {
  // The examples' path spelled out as slope_support.hpp has it.
  const auto d = coarse_settings();
  const auto sl = coarse_slope();
  critical_depth_options o;
  o.step = d.step;
  o.resolution = d.resolution;
  o.refine = critical_depth_options::march;
  o.march_back = d.march_back;
  o.relax.energy_window_steps = d.energy_window_steps;
  auto sm = make_slope_model<plane_strain>(sl);
  o.relax.time_step = scale_density_to_quantile(sm.model);
  dynamic_relaxation<mohr_coulomb_law, local_damping> st;
  const auto old = find_critical_depth(sm, st, o);

  const auto now = critical_depth<plane_strain>(presets::with_settings(to_scene(sl), d)).result;
  REQUIRE(old.history.size() == now.history.size());
  for (std::size_t k = 0; k < old.history.size(); ++k) {
    CHECK(old.history[k].depth == now.history[k].depth);
    CHECK(old.history[k].removed == now.history[k].removed);
    CHECK(old.history[k].relax.steps == now.history[k].relax.steps);
    CHECK(old.history[k].relax.verdict == now.history[k].relax.verdict);
  }
  CHECK(old.found == now.found);
  CHECK(old.depth == now.depth);
  CHECK(old.failed_depth == now.failed_depth);
}

TEST_CASE("A stage observer sees every stage of a search and changes nothing",
          "[scene][observer]") {
  // A march search (coarse stages, then the march back and on).
  const scene s = presets::with_settings(to_scene(coarse_slope()), coarse_settings());
  auto plain = prepare_scene<plane_strain>(s);
  auto st = scene_stepper(s);
  const auto without = critical_depth(plain, st);

  struct seen_stage {
    double announced, depth;
    long steps;
    verdict v;
    std::uint64_t state;
  };
  struct recorder {
    std::vector<seen_stage> seen;
    double next = NAN;
    void stage_starts(double depth) { next = depth; }
    void operator()(const stage_record& r, const model<plane_strain>& m) {
      seen.push_back({next, r.depth, r.relax.steps, r.relax.verdict, io::fingerprint(m)});
    }
  } rec;
  auto observed = prepare_scene<plane_strain>(s);
  auto st2 = scene_stepper(s);
  const auto with = critical_depth(observed, st2, rec);

  // Bit for bit the same search: bracket, stages, steps, and the final state.
  CHECK(with.found == without.found);
  CHECK(with.depth == without.depth);
  CHECK(with.failed_depth == without.failed_depth);
  CHECK(with.steps == without.steps);
  CHECK(with.stages == without.stages);
  CHECK(io::fingerprint(observed.sm.model) == io::fingerprint(plain.sm.model));
  // One call per stage run, in order, each told its depth before it began.
  REQUIRE(rec.seen.size() == with.history.size());
  bool refined = false;
  for (std::size_t k = 0; k < rec.seen.size(); ++k) {
    CHECK(rec.seen[k].announced == with.history[k].depth);
    CHECK(rec.seen[k].depth == with.history[k].depth);
    CHECK(rec.seen[k].steps == with.history[k].relax.steps);
    CHECK(rec.seen[k].v == with.history[k].relax.verdict);
    refined = refined || (k > 0 && with.history[k].depth < with.history[k - 1].depth);
  }
  CHECK(refined); // the march went back: the observer saw the refinement as well
  // The end state after the last stable stage is the state the search ends in.
  const auto last_stable = std::find_if(rec.seen.rbegin(), rec.seen.rend(),
                                        [&](const seen_stage& x) { return x.depth == with.depth; });
  REQUIRE(last_stable != rec.seen.rend());
  CHECK(last_stable->state == io::fingerprint(observed.sm.model));
  // The estimate of a progress line's n covers this search (it stopped at its first failure).
  CHECK(with.stages <= critical_depth_stage_estimate(observed));

  // run_stages: the same contract.
  auto ran = prepare_scene<plane_strain>(s);
  recorder rec2;
  const auto history = run_stages(ran, st2, rec2, true);
  REQUIRE(rec2.seen.size() == history.size());
  for (std::size_t k = 0; k < history.size(); ++k)
    CHECK(rec2.seen[k].announced == history[k].depth);
}

TEST_CASE("The general cutter fills a benched non-convex section exactly", "[scene][cut]") {
  scene s = base_scene();
  s.min_fraction = 0; // keep every piece: the areas must add up to the section's
  REQUIRE_FALSE(geometry::is_convex_ccw(s.section));
  const auto pieces = convex_pieces(s.section, 7);
  CHECK(pieces.size() == 2); // one chord from the berm's inner corner
  double area = 0;
  for (const auto& p : pieces) {
    CHECK(geometry::is_convex_ccw(p.outline));
    area += geometry::signed_area(p.outline);
  }
  // Tolerance: sums of exact polygon areas of a 600 m^2 section, round-off ~1e-13 relative.
  CHECK(area == Approx(geometry::signed_area(s.section)).epsilon(1e-12));

  REQUIRE(uniform_along_x(s));
  auto sm = build_scene_model<plane_strain>(s);
  CHECK_FALSE(sm.lattice);
  // Every block convex and counter-clockwise; areas add to the section's (round-off of a few
  // hundred clipped polygons: 1e-9 relative).
  for (int b = 0; b < sm.model.num_blocks(); ++b)
    REQUIRE(geometry::is_convex_ccw(sm.model.shape(b).outline));
  CHECK(total_measure(sm.model) == Approx(geometry::signed_area(s.section)).epsilon(1e-9));
  // Materials: the two sets, then intact rock; the construction chord's contacts are intact.
  REQUIRE(sm.model.materials().size() == 3);
  int chord = 0;
  const double r = 8 / std::tan(deg(60));
  for (int c = 0; c < sm.model.num_contacts(); ++c) {
    const auto n = sm.model.contact_normal(c);
    const auto p = sm.model.contact_centroid(c);
    if (std::abs(std::abs(n.x()) - 1) < 1e-12 && std::abs(p.x() - (r + 3)) < 1e-9) {
      ++chord;
      CHECK(sm.model.contact_material(c) == 2);
    }
  }
  CHECK(chord > 0);
}

TEST_CASE("A 4-set 3D scene: volumes add up, blocks are convex, contacts pair faces",
          "[scene][cut]") {
  scene s = base_scene();
  s.min_fraction = 0;
  s.sets.push_back(presets::joint_set_deg("c", 80, 20, 4.0, presets::joint(0.1)));
  s.sets.push_back(presets::joint_set_deg("d", 10, 200, 5.0, presets::joint(0.1)));
  REQUIRE_FALSE(uniform_along_x(s));
  REQUIRE_FALSE(runs_plane_strain(s));
  auto sm = build_scene_model<space_3d>(s);
  CHECK_FALSE(sm.lattice);
  const double v = geometry::signed_area(s.section) * s.length_x;
  // Tolerance: exact polyhedron volumes of ~1000 clipped pieces; 1e-9 relative covers round-off.
  CHECK(total_measure(sm.model) == Approx(v).epsilon(1e-9));
  for (int b = 0; b < sm.model.num_blocks(); ++b) {
    REQUIRE(sm.model.measure(b) > 0);
    // Convex: every vertex inside every face plane (1e-9 m: round-off of the clipping).
    const auto& faces = sm.model.shape(b).body.faces;
    for (const auto& f : faces)
      for (const auto& g : faces)
        for (const auto& p : g.loop)
          REQUIRE(f.normal.dot(p) <= f.offset + 1e-9);
  }
  REQUIRE(sm.model.num_contacts() > sm.model.num_blocks());
  for (int c = 0; c < sm.model.num_contacts(); ++c) {
    REQUIRE(sm.model.contact_block_i(c) != sm.model.contact_block_j(c));
    REQUIRE(sm.model.contact_material(c) >= 0);
    REQUIRE(sm.model.contact_material(c) <= 4);
  }
}

TEST_CASE("Persistence: the open fraction of a set's planes within one period per plane",
          "[scene][persistence]") {
  for (const auto layout : {persistence_spec::regular, persistence_spec::random}) {
    INFO("layout " << (layout == persistence_spec::regular ? "regular" : "random"));
    scene s;
    s.section = rectangle(0, 0, 80, 40);
    s.sets = {presets::joint_set_deg("weak", 30, 270, 4.0, presets::joint(0.1)),
              presets::joint_set_deg("steep", 80, 90, 5.0, presets::joint(0.1))};
    auto& p = s.sets[0].persistence;
    p.fraction = 0.6;
    p.trace_length = 3.0;
    p.layout = layout;
    p.seed = 7;
    auto sm = build_scene_model<plane_strain>(s);
    CHECK_FALSE(sm.lattice);
    // Edges on set 0's planes: open (tag 0) or bridge (tag 2), counted once per block side.
    double open = 0, total = 0;
    long planes = 0;
    std::vector<long> seen;
    const auto set0 = scene_joint_sets(s)[0];
    const Eigen::Vector2d n(set0.normal().y(), set0.normal().z());
    for (int b = 0; b < sm.model.num_blocks(); ++b) {
      const auto& sh = sm.model.shape(b);
      for (std::size_t e = 0; e < sh.outline.size(); ++e) {
        const auto a = sh.outline[e], z = sh.outline[(e + 1) % sh.outline.size()];
        const Eigen::Vector2d d = z - a;
        const Eigen::Vector2d out(d.y(), -d.x());
        // Count each plane once: the side whose outward normal is +n.
        if (out.normalized().dot(n) < 1 - 1e-9) continue;
        const int t = sh.edge_tag[e];
        if (t != 0 && t != 2) continue;
        total += d.norm();
        if (t == 0) open += d.norm();
        const long i = std::lround((n.dot(a) - set0.offset) / set0.spacing);
        if (std::find(seen.begin(), seen.end(), i) == seen.end()) seen.push_back(i);
      }
    }
    planes = static_cast<long>(seen.size());
    REQUIRE(total > 0);
    const double period = p.trace_length / p.fraction;
    // Regular: a plane's open length differs from fraction x length by less than one period
    // (the partial periods at its two ends). Random: bridges uniform in [0, 2 mean], the sum of
    // ~N = total / period bridges has a standard deviation of mean bridge sqrt(N / 3) (2 m x
    // sqrt(N / 3)); 4 of those plus the one-period ends bound it.
    double bound = planes * period;
    if (layout == persistence_spec::random)
      bound += 4 * (period - p.trace_length) * std::sqrt(total / period / 3);
    CHECK(std::abs(open - p.fraction * total) < bound);
    CHECK(std::abs(open / total - p.fraction) < 0.1);
    // Contacts on the bridges are intact rock (material 2), on the traces the joint's.
    double joint_area = 0, bridge_area = 0;
    for (int c = 0; c < sm.model.num_contacts(); ++c) {
      if (std::abs(std::abs(sm.model.contact_normal(c).dot(n)) - 1) > 1e-9) continue;
      const double a = sm.model.point_area(c, 0) + sm.model.point_area(c, 1);
      (sm.model.contact_material(c) == 0 ? joint_area : bridge_area) += a;
    }
    // Interior planes only carry contacts; their open share is the fraction within the bound.
    CHECK(std::abs(joint_area / (joint_area + bridge_area) - p.fraction) < 0.1);
  }
}

TEST_CASE("Boundary conditions by side", "[scene][bc]") {
  scene s;
  s.section = rectangle(0, 0, 20, 10);
  s.length_x = 6;
  s.sets = {presets::joint_set_deg("v", 90, 90, 5.0, presets::joint(0.1)),
            presets::joint_set_deg("h", 0, 90, 5.0, presets::joint(0.1)),
            presets::joint_set_deg("x", 90, 0, 3.0, presets::joint(0.1))};
  s.boundaries.bottom = boundary_kind::roller;
  s.boundaries.back = boundary_kind::free;
  s.boundaries.front = boundary_kind::fixed;
  s.boundaries.sides = boundary_kind::fixed;
  auto two = build_scene_model<plane_strain>(s);
  REQUIRE(two.lattice);
  REQUIRE(two.model.num_blocks() == 8);
  for (int b = 0; b < two.model.num_blocks(); ++b) {
    const auto c = two.section_centroid[static_cast<std::size_t>(b)];
    unsigned want = 0;
    if (c.y() < 5) want |= dof_uz;  // bottom row: roller
    if (c.x() < 5) want |= dof_all; // front column: fixed
    CHECK(two.model.fixed_dofs(b) == want);
  }
  auto three = build_scene_model<space_3d>(s);
  REQUIRE(three.model.num_blocks() == 16);
  for (int b = 0; b < three.model.num_blocks(); ++b)
    CHECK(three.model.fixed_dofs(b) == dof_all); // every block touches an x side (3 m cells)
  s.boundaries.sides = boundary_kind::roller;
  s.length_x = 9;
  auto rollers = build_scene_model<space_3d>(s);
  for (int b = 0; b < rollers.model.num_blocks(); ++b) {
    const auto c = rollers.model.centroid(b);
    unsigned want = 0;
    if (c.z() < 5) want |= dof_uz;
    if (c.y() < 5) want |= dof_all;
    if (c.x() < 3 || c.x() > 6) want |= dof_ux;
    CHECK(rollers.model.fixed_dofs(b) == want);
  }
}

TEST_CASE("A block on a dropped sliver of the bottom rests on it: lattice and general cutter alike",
          "[scene][bc]") {
  // A bedding plane 4 cm above the base: the 4 cm band under it is cut into pieces below
  // min_fraction (0.2: of a lattice cell, or of the general cutter's median piece) and dropped,
  // so no block of the bottom row touches the base. The lattice path holds those whole cells
  // (their neighbour cell lies below the bottom, lattice_support); the general cutter's path
  // holds a block sharing a face with a dropped piece that touches the bottom (dropped_support),
  // clipped or not. Without it nothing under the bottom row would be held. The front is fixed:
  // lattice_support holds whole cells only, not the clipped corner cell.
  auto box = [](int sets, bool clip) {
    scene s;
    s.section = rectangle(0, 0, 40, 24);
    s.sets = {presets::joint_set_deg("bedding", 0, 90, 2.5, presets::joint(0.0, 30)),
              presets::joint_set_deg("steep", 80, 90, 3.7, presets::joint(0.0, 30)),
              presets::joint_set_deg("out", 60, 270, 3.1, presets::joint(0.0, 30))};
    s.sets.resize(static_cast<std::size_t>(sets));
    s.sets[0].offset = 0.04;
    s.clip = clip;
    s.min_fraction = 0.2;
    s.boundaries.front = boundary_kind::fixed;
    return s;
  };
  const scene cases[] = {box(2, true), box(3, false), box(3, true)};
  for (const auto& s : cases) {
    const bool general = s.sets.size() == 3;
    INFO((general ? "general cutter" : "lattice") << ", clip " << s.clip);
    const auto gen = generate_scene_blocks<plane_strain>(s);
    REQUIRE(gen.lattice == !general);
    auto sm = build_scene_model<plane_strain>(s);
    // Every block whose lowest point is the bedding plane (none reaches the base) is held.
    int lowest = 0;
    for (int b = 0; b < sm.model.num_blocks(); ++b) {
      const auto bb = shape_bounds(sm.model.shape(b));
      CHECK(bb.lo.y() > 0.03); // the band is gone
      if (bb.lo.y() < 0.04 + 1e-6) {
        ++lowest;
        CHECK((sm.model.fixed_dofs(b) & dof_uz) != 0);
      }
    }
    CHECK(lowest >= 10); // the bottom row: 40 m of 3-4 m blocks
    auto p = prepare_scene<plane_strain>(s);
    auto st = scene_stepper(s);
    CHECK(run_stage(p.sm, st, 0.0, stage_region{}, p.relax).relax.verdict == verdict::stable);
    if (general) { // without the rule the bottom row between the front and back is not held
      model<plane_strain> loose(gen.blocks.blocks, gen.materials, s.unit_weight / s.gravity);
      apply_boundaries(loose, s, false);
      int hanging = 0;
      for (int b = 0; b < loose.num_blocks(); ++b) {
        const auto bb = shape_bounds(loose.shape(b));
        if (bb.lo.y() < 0.04 + 1e-6 && bb.lo.x() > 1e-6 && bb.hi.x() < 40 - 1e-6)
          hanging += (loose.fixed_dofs(b) & dof_uz) == 0;
      }
      CHECK(hanging >= 5);
    }
  }
}

TEST_CASE("Plane strain is chosen when the scene is uniform along x, and can be overridden",
          "[scene][dimension]") {
  scene s = base_scene();
  CHECK(runs_plane_strain(s));
  s.sets.push_back(presets::joint_set_deg("normal to x", 90, 180, 4.0, presets::joint(0.1)));
  CHECK(runs_plane_strain(s)); // planes parallel to the section do not cut it
  s.dimension = dimension_choice::three_d;
  CHECK_FALSE(runs_plane_strain(s));
  s.dimension = dimension_choice::automatic;
  s.sets.push_back(presets::joint_set_deg("oblique", 60, 250, 4.0, presets::joint(0.1)));
  CHECK_FALSE(runs_plane_strain(s));
  s.dimension = dimension_choice::plane_strain;
  const auto msg = error_of([&] { runs_plane_strain(s); });
  CHECK(msg.find("scene.dimension") != std::string::npos);
  CHECK(msg.find("joint set 3 ('oblique')") != std::string::npos);
  const auto build_msg = error_of([&] { build_scene_model<plane_strain>(s); });
  CHECK(build_msg.find("not uniform along x") != std::string::npos);
}

TEST_CASE("Excavation of a benched profile: faces from the toe, depths as face heights",
          "[scene][excavation]") {
  scene s = base_scene();
  const double r = 8 / std::tan(deg(60));
  const auto ground = ground_profile(s.section);
  REQUIRE(ground.front() == geometry::vec2(0, 4));
  CHECK(excavation_max_depth(s) == Approx(16)); // the plateau at 20 m, the toe at 4 m
  // On the lower face the face height is the depth; at the berm's level the face stands at the
  // berm's inner corner; on the upper face again the face height.
  CHECK(excavation_region(s, 4).box.y_face == Approx(r / 2));
  CHECK(excavation_region(s, 4).box.z_floor == 4);
  CHECK(excavation_region(s, 8).box.y_face == Approx(r));
  CHECK(excavation_region(s, 12).box.y_face == Approx(r + 3 + r / 2));
  s.excavation.kind = excavation_spec::horizontal_layers;
  s.excavation.final_depth = 12;
  CHECK(excavation_region(s, 3).box.y_face == Approx(r + 3 + r / 2));
  CHECK(excavation_region(s, 3).box.z_floor == Approx(4 + 12 - 3));
  s.excavation.kind = excavation_spec::polygons;
  s.excavation.stage_polygons = {rectangle(0, 4, 3, 12), rectangle(3, 4, 10, 20)};
  s.excavation.stage_depths = {4, 8};
  const auto plan = excavation_plan_of(s);
  REQUIRE(plan.size() == 2);
  CHECK(plan[0].region.polygons.size() == 1);
  CHECK(plan[1].region.polygons.size() == 2);
  CHECK(plan[1].region.contains({5, 15}));
  CHECK_FALSE(plan[0].region.contains({5, 15}));
  // A preset uses the slope's own expressions.
  const scene p = presets::sect41();
  CHECK(excavation_region(p, 10).box.y_face == 10 / std::tan(deg(45)));
  CHECK(excavation_max_depth(p) == p.slope->height());
}

TEST_CASE("A polygon-staged scene runs its stages to a verdict", "[scene][excavation]") {
  scene s;
  s.section = {{0, 0}, {24, 0}, {24, 16}, {12, 16}, {0, 4}};
  s.sets = {presets::joint_set_deg("a", 60, 270, 4.0, presets::joint(0.5)),
            presets::joint_set_deg("b", 30, 90, 4.0, presets::joint(0.5))};
  s.excavation.kind = excavation_spec::polygons;
  s.excavation.stage_polygons = {rectangle(-1, 4, 4, 20)};
  s.excavation.stage_depths = {5};
  const auto r = critical_depth<plane_strain>(s);
  REQUIRE(r.result.history.size() == 2);
  CHECK(r.result.history[1].removed > 0);
  CHECK(r.result.history[0].relax.verdict == verdict::stable);
}

TEST_CASE("Bad scenes are refused naming the field", "[scene][bad]") {
  struct bad_case {
    const char* field;
    std::function<void(scene&)> spoil;
  };
  const std::vector<bad_case> cases{
      {"scene.section vertex count", [](scene& s) { s.section.resize(2); }},
      {"scene.section signed area",
       [](scene& s) { std::reverse(s.section.begin(), s.section.end()); }},
      {"scene.section edges", [](scene& s) { std::swap(s.section[1], s.section[2]); }},
      {"scene.section[3] (y, z)", [](scene& s) { s.section[3].x() = NAN; }},
      {"scene.length_x", [](scene& s) { s.length_x = 0; }},
      {"scene.sets count", [](scene& s) { s.sets.clear(); }},
      {"scene.sets count", [](scene& s) { s.sets.resize(9, s.sets[0]); }},
      {"scene.sets[1] ('b').dip", [](scene& s) { s.sets[1].dip = deg(95); }},
      {"scene.sets[0] ('a').spacing", [](scene& s) { s.sets[0].spacing = 0; }},
      {"scene.sets[0] ('a').offset", [](scene& s) { s.sets[0].offset = INFINITY; }},
      {"scene.sets[0] ('a').dip_direction", [](scene& s) { s.sets[0].dip_direction = NAN; }},
      {"scene.sets[0] ('a').persistence.fraction",
       [](scene& s) { s.sets[0].persistence.fraction = 0; }},
      {"scene.sets[0] ('a').persistence.fraction",
       [](scene& s) { s.sets[0].persistence.fraction = 1.5; }},
      {"scene.sets[0] ('a').persistence.trace_length",
       [](scene& s) { s.sets[0].persistence.trace_length = -1; }},
      {"scene.sets[0] ('a').persistence.stagger",
       [](scene& s) { s.sets[0].persistence.stagger = 2; }},
      {"scene.sets[1] ('b').material", [](scene& s) { s.sets[1].material.cohesion = -1; }},
      {"scene.intact_rock", [](scene& s) { s.intact_rock.friction_angle = deg(90); }},
      {"scene.unit_weight", [](scene& s) { s.unit_weight = -1; }},
      {"scene.gravity", [](scene& s) { s.gravity = 0; }},
      {"scene.min_fraction", [](scene& s) { s.min_fraction = 1; }},
      {"scene.reference component 1", [](scene& s) { s.reference.y() = INFINITY; }},
      {"scene.excavation.step", [](scene& s) { s.excavation.step = 0; }},
      {"scene.excavation.final_depth",
       [](scene& s) { s.excavation.kind = excavation_spec::horizontal_layers; }},
      {"scene.excavation.stage_depths count",
       [](scene& s) {
         s.excavation.kind = excavation_spec::polygons;
         s.excavation.stage_polygons = {rectangle(0, 0, 1, 1)};
       }},
      {"scene.excavation.stage_depths[1]",
       [](scene& s) {
         s.excavation.kind = excavation_spec::polygons;
         s.excavation.stage_polygons = {rectangle(0, 0, 1, 1), rectangle(0, 0, 2, 2)};
         s.excavation.stage_depths = {2, 1};
       }},
      {"scene.solver.damping_coefficient", [](scene& s) { s.solver.damping_coefficient = 1; }},
      {"scene.solver.relax", [](scene& s) { s.solver.relax.tolerance = -1; }},
      {"scene.search.resolution", [](scene& s) { s.search.resolution = 0; }},
      {"scene.search.march_back", [](scene& s) { s.search.march_back = -1; }},
  };
  for (const auto& c : cases) {
    scene s = base_scene();
    c.spoil(s);
    const auto msg = error_of([&] { validate(s); });
    INFO("expected field " << c.field << ", got: " << msg);
    CHECK(msg.find(c.field) != std::string::npos);
    CHECK(error_of([&] { build_scene_model<space_3d>(s); }) == msg);
  }
  // Too many blocks: refused with the estimate before anything is cut.
  scene s = base_scene();
  s.sets[0].spacing = 1e-3;
  s.sets[1].spacing = 1e-3;
  s.sets.push_back(presets::joint_set_deg("c", 90, 0, 1e-3, presets::joint(0.1)));
  s.sets[2].persistence.fraction = 0.5;
  const auto msg = error_of([&] { build_scene_model<space_3d>(s); });
  CHECK(msg.find("blocks, above the limit") != std::string::npos);
  CHECK(msg.find("GiB needed") != std::string::npos);
}

TEST_CASE("The estimate before cutting is of the order of the blocks cut", "[scene][budget]") {
  // The estimate guards memory: it must not be far below the real count (a model the budget
  // let through would not fit) nor far above (a model refused that would fit). Within a factor
  // 2 either way on the lattice and on the general path, 2D and 3D.
  auto check = [](const scene& s) {
    const auto e = estimate_scene(s);
    const double n =
        e.plane_strain ? static_cast<double>(build_scene_model<plane_strain>(s).model.num_blocks())
                       : static_cast<double>(build_scene_model<space_3d>(s).model.num_blocks());
    INFO(s.name << ": estimate " << e.blocks << ", cut " << n);
    CHECK(e.blocks > 0.5 * n);
    CHECK(e.blocks < 2.0 * n);
  };
  check(presets::sect41());
  check(presets::benched_four_sets());
  check(presets::wedge_3d());
  scene s = base_scene();
  s.name = "benched 2D";
  check(s);
}

TEST_CASE("Random persistence: the seed gives the layout, bit for bit", "[scene][persistence]") {
  scene s = base_scene();
  s.sets[0].persistence.fraction = 0.5;
  s.sets[0].persistence.trace_length = 2;
  s.sets[0].persistence.layout = persistence_spec::random;
  auto a = build_scene_model<plane_strain>(s);
  auto b = build_scene_model<plane_strain>(s);
  require_same_model(a.model, b.model, a.section_centroid, b.section_centroid);
  s.sets[0].persistence.seed = 2;
  auto c = build_scene_model<plane_strain>(s);
  int differing = 0;
  for (int i = 0; i < std::min(a.model.num_blocks(), c.model.num_blocks()); ++i)
    differing += !same_shape(a.model.shape(i), c.model.shape(i));
  CHECK(differing > 0);
}

TEST_CASE("The shipped 3D scenes build: the benched cut is not uniform along x", "[scene][cut]") {
  const scene benched = presets::benched_four_sets();
  CHECK_FALSE(runs_plane_strain(benched));
  auto sm = build_scene_model<space_3d>(benched);
  CHECK_FALSE(sm.lattice);
  // Tolerance: slivers below 5 % of the median piece are dropped; they are a small part of it.
  double v = 0;
  for (int b = 0; b < sm.model.num_blocks(); ++b)
    v += sm.model.measure(b);
  const double full = geometry::signed_area(benched.section) * benched.length_x;
  CHECK(v <= full * (1 + 1e-9));
  CHECK(v > 0.98 * full);
  const scene wedge = presets::wedge_3d();
  CHECK_FALSE(runs_plane_strain(wedge));
  CHECK(build_scene_model<space_3d>(wedge).model.num_contacts() > 0);
}

TEST_CASE("A scene's adaptive damping: the policy with the scene's ratio, the same stages and Ds "
          "as local damping on the coarse slope, each stable stage in fewer steps",
          "[scene][damping]") {
  scene s = presets::with_settings(to_scene(coarse_slope()), coarse_settings());
  auto local_run = prepare_scene<plane_strain>(s);
  auto local_stepper = scene_stepper(s);
  const auto local = critical_depth(local_run, local_stepper);

  s.solver.damping = solver_spec::adaptive;
  s.solver.damping_coefficient = 1.0;
  REQUIRE_NOTHROW(validate(s));
  auto st = scene_stepper<mohr_coulomb_law, adaptive_damping>(s);
  CHECK(st.damping.ratio == 1.0);
  auto adaptive_run = prepare_scene<plane_strain>(s);
  const auto adaptive = critical_depth(adaptive_run, st);
  // Critically damped relaxation of the lowest mode against Cundall's 0.8: the same stages and
  // Ds, and every stable stage in fewer steps (here 340-480 against 760-1160). A slide under
  // viscous damping runs at a terminal speed, so the energy criterion (kinetic energy rising)
  // cannot always end a failed stage; relax()'s sustained-slide criterion then does (measured
  // 7,000 steps against local damping's 5,000). From the elastic-first start state (the default)
  // the failed stages' slides accelerate instead, and the energy criterion ends them. Either way
  // an energy-window criterion ends them: before the sustained-slide criterion, the failure
  // distance ended those stages after 73,540 steps, and 10 windows of 1,000 steps is the bound
  // that tells the two apart.
  REQUIRE(local.found);
  REQUIRE(adaptive.found);
  CHECK(adaptive.depth == local.depth);
  CHECK(adaptive.failed_depth == local.failed_depth);
  REQUIRE(adaptive.history.size() == local.history.size());
  for (std::size_t k = 0; k < local.history.size(); ++k) {
    const auto &l = local.history[k], &a = adaptive.history[k];
    INFO("stage " << k << " at " << l.depth << " m: local " << l.relax.steps << " steps, adaptive "
                  << a.relax.steps);
    CHECK(a.depth == l.depth);
    CHECK(a.relax.verdict == l.relax.verdict);
    if (l.relax.verdict == verdict::stable && l.relax.steps > 40) // 40: two checks, nothing to do
      CHECK(a.relax.steps < l.relax.steps);
    if (l.relax.verdict == verdict::failed) {
      CHECK_THAT(a.relax.reason, Catch::Contains("sustained slide") ||
                                     Catch::Contains("kinetic energy kept rising"));
      CHECK(a.relax.steps <= 10 * s.solver.relax.energy_window_steps);
    }
  }

  // A ratio outside (0, 2] is refused by name.
  s.solver.damping_coefficient = 0;
  CHECK_THROWS_WITH(validate(s), Catch::Contains("scene.solver.damping_coefficient") &&
                                     Catch::Contains("(0, 2] for adaptive damping"));
}
