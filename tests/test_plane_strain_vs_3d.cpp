// The plane-strain model against the 3D model with rollers (docs/MODEL.md sect. 2): the same
// jointed slope generated both ways, one slab of unit length along x (the set normal to x has
// spacing 1 = length_x), every 3D block constrained by dof_plane_strain_rollers. Per unit length
// the two are the same mechanical system: masses and the inertia about x agree, the 3D face of
// length L and depth 1 has its 4 corner points (A/4 each) at the 2D segment's 2 ends (A/2 each),
// and the constrained DOFs never move. So with the same time step the trajectories agree to
// round-off, and so do the relax() verdicts and the moving blocks.
#include "core_scenes.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace core_scenes;

namespace {

fdem::joint_set set_of(double dip_direction, double dip, double spacing, double offset,
                       const fdem::joint_material& mat) {
  fdem::joint_set s;
  s.dip_direction = dip_direction;
  s.dip = dip;
  s.spacing = spacing;
  s.offset = offset;
  s.material = mat;
  return s;
}

struct pair_of_models {
  fdem::model<fdem::plane_strain> m2;
  fdem::model<fdem::space_3d> m3;
  std::vector<int> to3; ///< 3D block of each 2D block
};

// The paper's three sets (set 1 dipping theta out of the face, set 2 normal to it, set 3 normal
// to x) in a small slope section; blocks kept whole by centroid. The base row and the back
// column are fixed.
pair_of_models slope(const fdem::joint_material& mat, double theta) {
  const std::vector<fdem::joint_set> sets{set_of(3 * pi / 2, theta, 1.0, 0.1, mat),
                                          set_of(pi / 2, pi / 2 - theta, 1.0, 0.3, mat),
                                          set_of(0.0, pi / 2, 1.0, 0.0, mat)};
  const fdem::prism_domain dom{{{0, 0}, {8, 0}, {8, 5}, {5, 5}, {1, 0.8}, {0, 0.8}}, 1.0};
  const auto rm2 = fdem::generate_plane_strain(sets, dom);
  const auto rm3 = fdem::generate_3d(sets, dom);
  pair_of_models p{
      fdem::model<fdem::plane_strain>(rm2, density), fdem::model<fdem::space_3d>(rm3, density), {}};
  REQUIRE(p.m2.num_blocks() == p.m3.num_blocks());
  REQUIRE(p.m2.num_contacts() == p.m3.num_contacts()); // no contacts across x: one slab
  // Match the blocks by centroid (y, z).
  for (int b = 0; b < p.m2.num_blocks(); ++b) {
    int match = -1;
    for (int q = 0; q < p.m3.num_blocks(); ++q) {
      const vec3 c3 = p.m3.centroid(q);
      if ((vec2(c3.y(), c3.z()) - p.m2.centroid(b)).norm() < 1e-9 && std::abs(c3.x() - 0.5) < 1e-9)
        match = q;
    }
    REQUIRE(match >= 0);
    p.to3.push_back(match);
    CHECK(p.m3.real_mass(match) == Approx(p.m2.real_mass(b)).epsilon(1e-12));
  }
  for (int b = 0; b < p.m2.num_blocks(); ++b) {
    const vec2 c = p.m2.centroid(b);
    const int q = p.to3[static_cast<std::size_t>(b)];
    if (c.y() < 0.6 || c.x() > 7.3) {
      p.m2.fix(b);
      p.m3.fix(q);
    } else {
      p.m3.constrain(q, fdem::dof_plane_strain_rollers);
    }
  }
  REQUIRE(p.m2.num_free_blocks() == p.m3.num_free_blocks());
  REQUIRE(p.m2.num_free_blocks() >= 10);
  return p;
}

} // namespace

TEST_CASE("plane strain and 3D with rollers: the same trajectory and equilibrium",
          "[plane_strain_vs_3d]") {
  const serial_threads serial;
  // Joints strong enough to hold (the paper's joint: c = 0.13 MPa), so the slope settles.
  auto p = slope(fdem::paper_joint(), 60 * pi / 180);
  const double dt = 0.8 * std::min(p.m2.stable_time_step(1.0), p.m3.stable_time_step(1.0));
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> s2, s3;
  s2.do_steps(p.m2, dt, 3000);
  s3.do_steps(p.m3, dt, 3000);
  double umax = 0, diff = 0, rdiff = 0, rmax = 0;
  for (int b = 0; b < p.m2.num_blocks(); ++b) {
    const int q = p.to3[static_cast<std::size_t>(b)];
    const vec3 u3 = p.m3.displacement(q);
    const vec2 u2 = p.m2.displacement(b);
    umax = std::max(umax, u2.norm());
    diff = std::max(diff, (vec2(u3.y(), u3.z()) - u2).norm());
    rmax = std::max(rmax, std::abs(p.m2.rotation(b)(0)));
    rdiff = std::max(rdiff, std::abs(p.m3.rotation(q)(0) - p.m2.rotation(b)(0)));
    // Rollers: nothing moves along x or turns about y, z.
    CHECK(u3.x() == 0.0);
    CHECK(p.m3.rotation(q)(1) == 0.0);
    CHECK(p.m3.rotation(q)(2) == 0.0);
  }
  INFO("after 3000 steps: max |u| " << umax << " m, max |u_3D - u_2D| " << diff << " m; max |th| "
                                    << rmax << ", max |th_3D - th_2D| " << rdiff);
  REQUIRE(umax > 1e-7); // something moved
  // Round-off: the two sum the same forces in different orders (4 points against 2, 3
  // components against 2), ~1e-16 relative per operation; over 3000 steps of a damped system
  // 1e-9 relative is far above that and far below any modelling difference (a 3x stiffness
  // error, a wrong mass or a lost contact changes displacements at O(1)).
  CHECK(diff <= 1e-9 * umax);
  CHECK(rdiff <= 1e-9 * rmax);

  // And the relaxations reach the same verdict and state.
  fdem::relax_options opt;
  opt.time_step = dt;
  opt.tolerance = 1e-7;
  const auto r2 = fdem::relax(s2, p.m2, opt);
  const auto r3 = fdem::relax(s3, p.m3, opt);
  CHECK(r2.verdict == fdem::verdict::stable);
  CHECK(r3.verdict == fdem::verdict::stable);
  diff = 0;
  for (int b = 0; b < p.m2.num_blocks(); ++b) {
    const vec3 u3 = p.m3.displacement(p.to3[static_cast<std::size_t>(b)]);
    diff = std::max(diff, (vec2(u3.y(), u3.z()) - p.m2.displacement(b)).norm());
    umax = std::max(umax, p.m2.displacement(b).norm());
  }
  INFO("relaxed: " << r2.steps << " / " << r3.steps << " steps; max |u_3D - u_2D| " << diff
                   << " m of max |u| " << umax << " m");
  // The relaxations may stop a check interval apart (their kinetic ratios use each model's own
  // frequency bound); by then the state is within the tolerance's share of the displacement.
  CHECK(diff <= 1e-4 * umax);
}

TEST_CASE("plane strain and 3D with rollers: the same failure", "[plane_strain_vs_3d]") {
  const serial_threads serial;
  // Cohesionless joints with phi = 25 deg under set 1 dipping 60 deg: the face blocks slide.
  auto p = slope(joint(25 * pi / 180, 0.0, 0.0), 60 * pi / 180);
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> s2, s3;
  fdem::relax_options opt;
  opt.time_step = 0.8 * std::min(p.m2.stable_time_step(1.0), p.m3.stable_time_step(1.0));
  // The same failure criterion in both: the default failure distance is 10 % of the smallest
  // block side, which in 3D is the unit depth along x, and the energy criterion weighs moments
  // by that side too; a fixed distance and no energy windows leave the trajectories to decide.
  opt.failure_distance = 0.1;
  opt.energy_windows = 0;
  const auto r2 = fdem::relax(s2, p.m2, opt);
  const auto r3 = fdem::relax(s3, p.m3, opt);
  INFO("plane strain: " << fdem::to_string(r2.verdict) << " after " << r2.steps << " steps, "
                        << r2.moving_blocks.size() << " moving; 3D: " << fdem::to_string(r3.verdict)
                        << " after " << r3.steps << " steps, " << r3.moving_blocks.size()
                        << " moving");
  CHECK(r2.verdict == fdem::verdict::failed);
  CHECK(r3.verdict == fdem::verdict::failed);
  CHECK(r2.steps == r3.steps);
  REQUIRE(r2.moving_blocks.size() == r3.moving_blocks.size());
  CHECK(!r2.moving_blocks.empty());
  std::vector<int> mapped;
  for (int b : r2.moving_blocks)
    mapped.push_back(p.to3[static_cast<std::size_t>(b)]);
  std::sort(mapped.begin(), mapped.end());
  std::vector<int> moving3 = r3.moving_blocks;
  std::sort(moving3.begin(), moving3.end());
  CHECK(mapped == moving3);
}
