// The slope layer: excavation plans of both procedures, excavate()'s removal rule, the support of
// keep-by-centroid boundary cells, and the critical-depth search against the LEM and between the
// plane-strain and the (thin) 3D model.
#include "fdem/excavation/staged.hpp"
#include "fdem/integrate/density_scaling.hpp"
#include "fdem/lem/polygon_wedge.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <string>
#include <vector>

using namespace fdem;
using Catch::Matchers::Contains;

namespace {

constexpr double gamma_rock = 26.46e3; // N/m^3, Sect. 4.1

/// A slope whose set 1 is the paper's joint with cohesion c [Pa], sets 2 and 3 intact rock.
slope_scene one_set_scene(const slope_geometry& g, double theta_deg, double c) {
  slope_scene s;
  s.geometry = g;
  s.theta = deg(theta_deg);
  s.materials[0].cohesion = c;
  return s;
}

using stepper = dynamic_relaxation<mohr_coulomb_law, local_damping>;

/// Progressive stages every `r` metres (no bisection), so Ds is the last stable depth of the
/// excavation as it advances, with resolution r.
template <class Space>
critical_depth_result progressive_depth(slope_model<Space>& sm, double r, double time_step = 0) {
  critical_depth_options o;
  o.step = o.resolution = r;
  o.relax.time_step = time_step;
  stepper st;
  return find_critical_depth(sm, st, o);
}

/// Coarse stages every `step` metres refined to `r` by `how`.
critical_depth_result refined_depth(const slope_scene& s, double step, double r,
                                    critical_depth_options::refine_type how) {
  auto sm = make_slope_model<plane_strain>(s);
  critical_depth_options o;
  o.step = step;
  o.resolution = r;
  o.refine = how;
  stepper st;
  return find_critical_depth(sm, st, o);
}

} // namespace

TEST_CASE("vertical-column plan: depths every step, the face at D / tan alpha, floor at the toe",
          "[slope][excavation]") {
  for (const double alpha_deg : {45.0, 60.0}) {
    const auto g = slope_geometry::paper_fig2(deg(alpha_deg));
    const auto plan = excavation_procedure::vertical().plan(g, 4.0, 10.0);
    REQUIRE(plan.size() == 3); // 4, 8 and the remainder stage at the requested 10
    const double depths[] = {4, 8, 10};
    for (std::size_t k = 0; k < plan.size(); ++k) {
      CHECK(plan[k].depth == Approx(depths[k]));
      CHECK(plan[k].region.y_face == Approx(depths[k] / std::tan(deg(alpha_deg))));
      CHECK(plan[k].region.z_floor == Approx(g.base));
    }
    // Without a maximum the plan runs to the crest.
    const auto full = excavation_procedure::vertical().plan(g, 5.0);
    CHECK(full.back().depth == Approx(g.height()));
    CHECK(full.back().region.y_face == Approx(g.slope_run));
  }
}

TEST_CASE("joint_set::offset_through puts a set-1 lattice plane through the toe of a cut",
          "[slope][generation]") {
  // The toe of a vertical-column cut at D is (D / tan(alpha), z_toe) (the face at y_face, the
  // floor at the toe level); with set 1's offset from offset_through(toe) the generated lattice
  // has a plane there: no block straddles it and set-1 faces lie on it beside the toe.
  const auto g = slope_geometry::paper_fig2(deg(45));
  for (const double depth : {8.0, 24.0, 31.0}) {
    const auto region = excavation_procedure::vertical().at(g, depth);
    CHECK(region.toe().x() == Approx(depth / std::tan(g.alpha)));
    CHECK(region.toe().y() == g.base);
    auto s = one_set_scene(g, 65, 0.13e6);
    const Eigen::Vector3d toe(0.0, region.toe().x(), region.toe().y());
    s.offsets[0] = s.joint_sets()[0].offset_through(toe);
    const auto set1 = s.joint_sets()[0];
    // Unchanged by a point anywhere on that plane (1e-10: rounding of n . p at |p| ~ 1e2 m), and
    // the plane one spacing away is a lattice plane too: the offsets differ by a multiple of the
    // spacing, so they give the same planes.
    const Eigen::Vector3d along(3.0, std::cos(s.theta), std::sin(s.theta)); // in the plane
    CHECK(set1.offset_through(toe + 7.0 * along) == Approx(set1.offset).margin(1e-10));
    CHECK(set1.offset_through(toe + set1.spacing * set1.normal()) ==
          Approx(set1.offset + set1.spacing));
    const auto sm = make_slope_model<plane_strain>(s);
    const auto& m = sm.model;
    // Distances from that plane in the section (y, z): n's (y, z) part; 1e-9 m is rounding of
    // coordinates ~1e2 m (the cells are cut from the planes, ~1e-14 relative).
    const Eigen::Vector2d n(set1.normal().y(), set1.normal().z());
    auto side = [&](const Eigen::Vector2d& v) { return n.dot(v) - set1.offset; };
    int straddling = 0, on_plane_near_toe = 0;
    for (int b = 0; b < m.num_blocks(); ++b) {
      const auto& o = m.shape(b).outline;
      double lo = 1e300, hi = -1e300;
      for (std::size_t i = 0; i < o.size(); ++i) {
        lo = std::min(lo, side(o[i]));
        hi = std::max(hi, side(o[i]));
        const auto& w = o[(i + 1) % o.size()];
        if (m.shape(b).edge_tag[i] == 0 && std::abs(side(o[i])) < 1e-9 &&
            std::abs(side(w)) < 1e-9 && (o[i] - region.toe()).norm() < 3.0)
          ++on_plane_near_toe;
      }
      straddling += lo < -1e-9 && hi > 1e-9;
    }
    INFO("D " << depth << " m");
    CHECK(straddling == 0);
    CHECK(on_plane_near_toe >= 2); // the cells on either side of the plane at the toe
  }
}

TEST_CASE("horizontal-layer plan: the face at the final position, the floor lowered from the top",
          "[slope][excavation]") {
  const auto g = slope_geometry::paper_fig2(deg(45));
  const auto proc = excavation_procedure::horizontal(35.0);
  const auto plan = proc.plan(g, 10.0);
  REQUIRE(plan.size() == 4); // 10, 20, 30, 35
  const double depths[] = {10, 20, 30, 35};
  for (std::size_t k = 0; k < plan.size(); ++k) {
    CHECK(plan[k].depth == Approx(depths[k]));
    CHECK(plan[k].region.y_face == Approx(35.0)); // 35 / tan 45
    CHECK(plan[k].region.z_floor == Approx(g.base + 35.0 - depths[k]));
  }
  // The last layer leaves the same cut as the vertical columns at the final depth.
  const auto v = excavation_procedure::vertical().at(g, 35.0);
  CHECK(plan.back().region.y_face == Approx(v.y_face));
  CHECK(plan.back().region.z_floor == Approx(v.z_floor));
}

TEST_CASE("a stage outside the domain throws, naming the value", "[slope][excavation]") {
  const auto g = slope_geometry::paper_fig2(deg(45)); // 50 m high
  const auto v = excavation_procedure::vertical();
  REQUIRE_THROWS_AS(v.at(g, 60.0), invalid_parameter);
  CHECK_THROWS_WITH(v.at(g, 60.0), Contains("excavation depth") && Contains("= 60") &&
                                       Contains("outside the domain"));
  CHECK_THROWS_WITH(v.at(g, -1.0), Contains("excavation depth") && Contains("= -1"));
  CHECK_THROWS_WITH(v.plan(g, 5.0, 55.0), Contains("= 55"));
  CHECK_THROWS_WITH(excavation_procedure::horizontal(70.0).at(g, 10.0),
                    Contains("final depth") && Contains("= 70"));
  CHECK_THROWS_WITH(excavation_procedure::horizontal(35.0).at(g, 40.0),
                    Contains("excavation depth") && Contains("= 40"));
  CHECK_THROWS_WITH(v.plan(g, 0.0), Contains("excavation step") && Contains("= 0"));
}

TEST_CASE("excavate() removes exactly the active blocks whose centroid is in the region",
          "[slope][excavation]") {
  const auto s = one_set_scene(slope_geometry::paper_fig2(deg(45)), 65, 0.13e6);
  auto check = [](auto sm) {
    auto& m = sm.model;
    constexpr int iy = std::decay_t<decltype(m)>::space::dim == 2 ? 0 : 1;
    constexpr int iz = iy + 1;
    for (const cut region : {cut{20.0, 10.0}, cut{35.0, 25.0}, cut{70.0, 10.0}}) {
      std::set<int> expected;
      std::vector<bool> before;
      for (int b = 0; b < m.num_blocks(); ++b) {
        const auto c = m.centroid(b);
        before.push_back(m.is_active(b));
        if (m.is_active(b) && c(iy) < region.y_face && c(iz) > region.z_floor) expected.insert(b);
      }
      REQUIRE(!expected.empty());
      const int removed = excavate(sm, region);
      CHECK(removed == static_cast<int>(expected.size()));
      int wrong = 0;
      for (int b = 0; b < m.num_blocks(); ++b)
        wrong += m.is_active(b) != (before[static_cast<std::size_t>(b)] && expected.count(b) == 0);
      CHECK(wrong == 0);
      CHECK(excavate(sm, region) == 0); // nothing left to remove there
    }
    CHECK(m.num_active_contacts() < m.num_contacts());
  };
  check(make_slope_model<plane_strain>(s));
  auto thin = s;
  thin.geometry.length_x = 4.0;
  check(make_slope_model<space_3d>(thin));
}

TEST_CASE("keep-by-centroid: every free whole cell has its neighbours inside the supports",
          "[slope][scene]") {
  // The bottom row of a kept-by-centroid lattice is jagged: a column's lowest cell can hang up
  // to a cell height above z = 0 with the cell under it dropped. Such cells rest on the support
  // and must be fixed, or the column slides out through the bottom (theta 80 deg: a 12 m wide
  // slab ran down at a 40 m cut before this rule).
  for (const double theta : {55.0, 65.0, 80.0}) {
    const auto sm = make_slope_model<plane_strain>(
        one_set_scene(slope_geometry::paper_fig2(deg(45)), theta, 0.13e6));
    const auto& m = sm.model;
    int fixed_off_bottom = 0;
    for (int b = 0; b < m.num_blocks(); ++b) {
      const auto& o = m.shape(b).outline;
      bool rests = false;
      for (std::size_t i = 0; i < o.size(); ++i) {
        const Eigen::Vector2d nb = o[i] + o[(i + 1) % o.size()] - m.centroid(b);
        rests = rests || nb.y() < 0 || nb.x() > sm.scene.geometry.width;
      }
      const auto bb = shape_bounds(m.shape(b));
      if (rests) CHECK(m.is_fixed(b));
      if (rests && bb.lo.y() > 1e-6 && bb.hi.x() < sm.scene.geometry.width - 1e-6)
        ++fixed_off_bottom;
    }
    CHECK(fixed_off_bottom > 0); // the rule does fix cells that do not touch z = 0
  }
}

TEST_CASE("coarse plane-strain critical depth, one joint set: within the discretisation of Eq. 9",
          "[slope][critical_depth]") {
  // theta 70 deg, set 1 the Sect. 4.1 joint (c 0.13 MPa, phi 30 deg); a slope tall enough for
  // the triangular wedge of Eq. 9 (checked with the clipped-polygon LEM of the same slope).
  const double theta = 70, r = 1.0, s = 2.0;
  const lem::joint_strength js{0.13e6, deg(30)};
  const double eq9 = lem::critical_depth_triangle(deg(45), deg(theta), js, gamma_rock).depth;
  const auto g = slope_geometry::holding_triangle(deg(45), deg(theta), eq9);
  const auto geo = lem::critical_depth_polygon(g.lem_slope(), g.base, deg(theta), js, gamma_rock);
  REQUIRE(geo.mode == lem::wedge_case::triangle);
  REQUIRE(geo.depth == Approx(eq9).epsilon(1e-6));

  auto scene = one_set_scene(g, theta, js.cohesion);
  scene.clip = true; // as the examples: the plane meets a smooth natural face
  auto sm = make_slope_model<plane_strain>(scene);
  const double dt = scale_density_to_quantile(sm.model);
  const auto res = progressive_depth(sm, r, dt);
  REQUIRE(res.found);
  CHECK(res.failed_depth == Approx(res.depth + r));
  // Tolerance from the discretisation, not from the answer: (1) Ds is the last stable stage, up
  // to r below the first failed one; (2) the plane that slides is the set-1 joint the cut exposes
  // first, whose foot lies within one horizontal plane spacing s / sin(theta) of the cut's foot;
  // (3) removal by centroid takes the toe block under that plane, shortening the sliding surface
  // by up to one block s. Each shifts the depth at which F = 1 by about its own length.
  const double tol = r + s / std::sin(deg(theta)) + s; // 5.1 m, 13 % of 38.7 m
  INFO("DEM Ds " << res.depth << " m, Eq. 9 " << eq9 << " m, tolerance " << tol << " m");
  CHECK(std::abs(res.depth - eq9) <= tol);
  CHECK(std::abs(res.depth - geo.depth) <= tol);
}

TEST_CASE("plane strain and a thin 3D slab with rollers give the same critical depth",
          "[slope][critical_depth][plane_strain_vs_3d]") {
  // A small slope (24 m high) with a weak set 1 (c 0.05 MPa): the 3D model is two 2 m slabs
  // along x (length_x = 2 spacings), every block a roller (u_x = 0) on x = 0 or x = X_L.
  const slope_geometry g{deg(45), 34.0, 24.0, 4.0, 4.0};
  const auto s = one_set_scene(g, 65, 0.05e6);
  const double r = 1.0;
  auto ps = make_slope_model<plane_strain>(s);
  auto d3 = make_slope_model<space_3d>(s);
  REQUIRE(d3.model.num_blocks() == 2 * ps.model.num_blocks());
  const auto r2 = progressive_depth(ps, r);
  const auto r3 = progressive_depth(d3, r);
  INFO("plane strain Ds " << r2.depth << " [" << r2.failed_depth << "], 3D Ds " << r3.depth << " ["
                          << r3.failed_depth << "]");
  REQUIRE(r2.found);
  REQUIRE(r3.found);
  // Per metre along x the two are the same system (docs/MODEL.md sect. 2): the same equilibria at
  // every stage, so the same verdicts and the same bracket, although the 3D model's set-3
  // contacts between the slabs give it another time step and path to each equilibrium.
  CHECK(r3.depth == Approx(r2.depth));
  CHECK(r3.failed_depth == Approx(r2.failed_depth));
}

TEST_CASE("march refinement finds the failure a bisection of coarse stages jumps over",
          "[slope][critical_depth]") {
  // Sect. 4.1's case on the Fig. 2 slope. A set-1 plane's wedge is heaviest when the advancing
  // cut first exposes the plane's toe; the face then cuts into it. So a stage can fail and a
  // deeper one stand: stages every 4 m can step over the failing depths, and the bisection of
  // their bracket never visits them. Marching at the resolution from one coarse stage before
  // the last stable one finds the first failure of the progressive excavation.
  const auto s = one_set_scene(slope_geometry::paper_fig2(deg(45)), 65, 0.13e6);
  auto sm = make_slope_model<plane_strain>(s);
  const auto progressive = progressive_depth(sm, 1.0);
  const auto march = refined_depth(s, 4.0, 1.0, critical_depth_options::march);
  const auto bisect = refined_depth(s, 4.0, 1.0, critical_depth_options::bisect);
  INFO("progressive Ds " << progressive.depth << ", march " << march.depth << " (" << march.stages
                         << " stages), bisection " << bisect.depth << " (" << bisect.stages
                         << " stages)");
  REQUIRE(progressive.found);
  REQUIRE(march.found);
  CHECK(march.depth == Approx(progressive.depth));
  CHECK(march.failed_depth == Approx(progressive.failed_depth));
  CHECK(march.stages < progressive.stages);
  CHECK(bisect.depth >= march.depth);
  // Coarse stages at the resolution are the progressive excavation already: the march keeps
  // their bracket instead of rerunning march_back + 1 of them from a saved state (same stages,
  // same deterministic verdicts, so exactly the progressive run, each depth relaxed once).
  const auto fine = refined_depth(s, 1.0, 1.0, critical_depth_options::march);
  CHECK(fine.depth == progressive.depth);
  CHECK(fine.failed_depth == progressive.failed_depth);
  CHECK(fine.stages == progressive.stages);
  CHECK(fine.steps == progressive.steps);
  for (std::size_t i = 1; i < fine.history.size(); ++i)
    CHECK(fine.history[i].depth > fine.history[i - 1].depth);
}
