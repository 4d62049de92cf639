// Limit equilibrium: Eqs. 6-13 against the paper's Table 1, against each other, and against the
// clipped-polygon computation of the same wedge.
#include "fdem/lem/plane_failure.hpp"
#include "fdem/lem/polygon_wedge.hpp"

#include "lem_test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

using namespace fdem::lem;
using Catch::Matchers::Contains;
using lem_test::deg;
using lem_test::thrown_message;

namespace {

const joint_strength sect45_joint{0.2e6, 30 * deg}; // Sect. 4.5 / Table 1: c = 0.2 MPa, phi = 30
constexpr double rock_unit_weight = 26.46e3;        // N/m^3

// Round-off comparisons: every quantity here is a handful of trig calls and products of
// O(1)..O(1e4) numbers, so 1e-12 relative leaves three orders of magnitude above double epsilon.
constexpr double round_off = 1e-12;

} // namespace

TEST_CASE("Eq. 9 reproduces Table 1's LEM row", "[lem]") {
  // Tolerance: the paper prints one decimal, so half a unit of it (0.05 m), plus 1e-9 because
  // 70 deg lands on 59.54998 m, a hair inside that half unit.
  const double thetas[] = {60, 65, 70, 75};
  const double printed[] = {52.4, 54.0, 59.5, 71.5};
  for (int i = 0; i < 4; ++i) {
    const critical_depth ds =
        critical_depth_triangle(thetas[i] * deg, sect45_joint, rock_unit_weight);
    INFO("theta = " << thetas[i] << " deg, D_s = " << ds.depth);
    REQUIRE(ds.exists);
    CHECK(ds.reason.empty());
    CHECK(std::abs(ds.depth - printed[i]) <= 0.05 + 1e-9);
  }
  // Table 1 prints 59 for 70 deg; Eq. 9 gives 59.550 m, so docs/MODEL.md's 59.5 is the right
  // rounding.
  const double at70 = critical_depth_triangle(70 * deg, sect45_joint, rock_unit_weight).depth;
  CHECK(at70 == Approx(59.54998).margin(1e-5));
  CHECK(std::abs(at70 - 59.0) > 0.5);
}

TEST_CASE("Eq. 8 at the DEM depths reproduces Table 1's factor-of-safety row", "[lem]") {
  // Tolerance: two printed decimals, half a unit of the last (0.005).
  const double thetas[] = {60, 65, 70, 75};
  const double dem_depths[] = {31, 32, 36.5, 44};
  const double printed[] = {1.46, 1.50, 1.50, 1.53};
  for (int i = 0; i < 4; ++i) {
    const double f = factor_of_safety_triangle(45 * deg, thetas[i] * deg, dem_depths[i],
                                               sect45_joint, rock_unit_weight);
    INFO("theta = " << thetas[i] << " deg, D = " << dem_depths[i] << " m, F = " << f);
    CHECK(std::abs(f - printed[i]) <= 0.005);
  }
  // The paper prints 1.49 at 70 deg; Eq. 8 gives 1.4988, which rounds to 1.50.
  const double f70 =
      factor_of_safety_triangle(45 * deg, 70 * deg, 36.5, sect45_joint, rock_unit_weight);
  CHECK(f70 == Approx(1.49880).margin(1e-5));
}

TEST_CASE("Eq. 8's two forms agree and F = 1 at Eq. 9's depth", "[lem]") {
  for (double alpha : {20.0, 45.0, 59.0}) {
    for (double theta : {35.0, 60.0, 65.0, 80.0}) {
      if (theta <= alpha) continue;
      for (double depth : {5.0, 31.0, 120.0}) {
        const double physical = factor_of_safety_triangle(alpha * deg, theta * deg, depth,
                                                          sect45_joint, rock_unit_weight);
        const double simplified = factor_of_safety_triangle_simplified(
            theta * deg, depth, sect45_joint, rock_unit_weight);
        CHECK(physical == Approx(simplified).epsilon(round_off));
      }
      const critical_depth ds =
          critical_depth_triangle(alpha * deg, theta * deg, sect45_joint, rock_unit_weight);
      REQUIRE(ds.exists);
      CHECK(factor_of_safety_triangle(alpha * deg, theta * deg, ds.depth, sect45_joint,
                                      rock_unit_weight) == Approx(1.0).epsilon(round_off));
    }
  }
  // Eq. 6 is the triangle's area: half the cut height times the horizontal reach of the exit.
  const double alpha = 45 * deg, theta = 65 * deg, depth = 20;
  const double exit_reach = depth / (std::tan(theta) - std::tan(alpha));
  CHECK(triangular_wedge_area(alpha, theta, depth) == Approx(0.5 * depth * exit_reach));
  CHECK(triangular_wedge_weight(alpha, theta, depth, rock_unit_weight) ==
        Approx(rock_unit_weight * 0.5 * depth * exit_reach));
}

TEST_CASE("Eq. 12 is where Eq. 11 is smallest", "[lem]") {
  // Scan step 0.001 deg: the located minimum is within one step of the true one.
  for (double phi : {0.0, 15.0, 30.0, 45.0}) {
    const joint_strength joint{0.2e6, phi * deg};
    double best_theta = 0, best_depth = std::numeric_limits<double>::infinity();
    for (double theta = phi + 0.5; theta < 89.5; theta += 0.001) {
      const double d = critical_depth_triangle(theta * deg, joint, rock_unit_weight).depth;
      if (d < best_depth) {
        best_depth = d;
        best_theta = theta;
      }
    }
    INFO("phi = " << phi << " deg");
    CHECK(std::abs(best_theta * deg - most_dangerous_theta(phi * deg)) <= 0.001 * deg);
  }
  CHECK(most_dangerous_theta(30 * deg) == Approx(60 * deg));
}

TEST_CASE("Sect. 4.5 cases and the continuity of Eq. 13 with Eq. 8", "[lem]") {
  const plateau_slope fig2 = make_plateau_slope(45 * deg, 70, 20); // Z_L = 50 m above the toe
  REQUIRE(fig2.height == Approx(50));
  const double theta = 65 * deg;
  // Case boundary: the plane through the cut's foot passes through the crest.
  const double boundary_depth = fig2.height * (1 - std::tan(fig2.alpha) / std::tan(theta));
  CHECK(sliding_case(fig2, theta, 0.99 * boundary_depth) == wedge_case::triangle);
  CHECK(sliding_case(fig2, theta, 1.01 * boundary_depth) == wedge_case::quadrilateral);
  // Back-boundary limit: the plane reaches the crest level at y = Y_L.
  const double back_depth = std::tan(fig2.alpha) * (fig2.width - fig2.height / std::tan(theta));
  CHECK(sliding_case(fig2, theta, 0.99 * back_depth) == wedge_case::quadrilateral);
  CHECK(sliding_case(fig2, theta, 1.01 * back_depth) == wedge_case::none);
  CHECK(sliding_case(fig2, 30 * deg, 1.0) == wedge_case::none);
  // A plane flatter than the face never exits on it but can still exit on the plateau.
  CHECK(sliding_case(make_plateau_slope(45 * deg, 200, 100), 40 * deg, 10) ==
        wedge_case::quadrilateral);

  const double f8 =
      factor_of_safety_triangle(fig2.alpha, theta, boundary_depth, sect45_joint, rock_unit_weight);
  const double f13 =
      factor_of_safety_quadrilateral(fig2, theta, boundary_depth, sect45_joint, rock_unit_weight);
  CHECK(f13 == Approx(f8).epsilon(round_off));
  // Either side of the boundary F moves by O(step), no jump: here |dF/dD| is about 0.08 per m,
  // so a 1e-6 m step moves F by about 1e-7, while a jump would be O(0.1).
  const double below =
      factor_of_safety_plateau(fig2, theta, boundary_depth - 1e-6, sect45_joint, rock_unit_weight);
  const double above =
      factor_of_safety_plateau(fig2, theta, boundary_depth + 1e-6, sect45_joint, rock_unit_weight);
  CHECK(std::abs(below - f8) < 1e-6);
  CHECK(std::abs(above - f8) < 1e-6);
  CHECK(above < below); // F falls as the cut deepens

  CHECK_THAT(thrown_message([&] {
               factor_of_safety_quadrilateral(fig2, theta, 0.5 * boundary_depth, sect45_joint,
                                              rock_unit_weight);
             }),
             Contains("theta = ") && Contains("case 2"));
  CHECK_THAT(thrown_message([&] {
               factor_of_safety_plateau(fig2, theta, 1.01 * back_depth, sect45_joint,
                                        rock_unit_weight);
             }),
             Contains("depth = ") && Contains("back boundary"));
}

TEST_CASE("The clipped polygon gives Eq. 8 in case 1 and Eq. 13 in case 2", "[lem]") {
  const plateau_slope fig2 = make_plateau_slope(45 * deg, 70, 20);
  for (double base : {0.0, 10.0}) { // Fig. 10 has no base, Fig. 2 has 10 m: same wedge
    for (double theta_deg : {40.0, 50.0, 60.0, 65.0, 70.0, 75.0, 85.0}) { // 40 < alpha: case 2 only
      const double theta = theta_deg * deg;
      for (double depth : {2.0, 8.0, 15.0, 25.0, 31.0, 36.5, 44.0, 50.0}) {
        const wedge_case mode = sliding_case(fig2, theta, depth);
        if (mode == wedge_case::none) continue;
        const double cut_y = depth / std::tan(fig2.alpha);
        const polygon_wedge w =
            wedge_above_plane(excavated_section(fig2, base, depth), {{cut_y, base}, theta});
        INFO("base " << base << ", theta " << theta_deg << ", D " << depth);
        if (mode == wedge_case::triangle) {
          CHECK(w.region.size() == 3);
          CHECK(w.area ==
                Approx(triangular_wedge_area(fig2.alpha, theta, depth)).epsilon(round_off));
          CHECK(w.sliding_length ==
                Approx(triangular_sliding_length(fig2.alpha, theta, depth)).epsilon(round_off));
        } else {
          CHECK(w.sliding_length == Approx(fig2.height / std::sin(theta)).epsilon(round_off));
          CHECK(w.exit[1] == Approx(base + fig2.height).epsilon(round_off));
        }
        CHECK(factor_of_safety(w, sect45_joint, rock_unit_weight) ==
              Approx(factor_of_safety_plateau(fig2, theta, depth, sect45_joint, rock_unit_weight))
                  .epsilon(round_off));
      }
    }
  }
}

TEST_CASE("Critical depth on a plateau slope: closed forms and polygon agree", "[lem]") {
  // Bisection runs to 1e-9 m; the answers are compared at 1e-6 m, far above that and far
  // below anything that matters for a slope.
  const double bisect_tol = 1e-9, agree = 1e-6;
  SECTION("case 1 root equals Eq. 9") {
    const plateau_slope tall = make_plateau_slope(45 * deg, 300, 100);
    for (double theta_deg : {60.0, 65.0, 70.0, 75.0}) {
      const double theta = theta_deg * deg;
      const double eq9 = critical_depth_triangle(theta, sect45_joint, rock_unit_weight).depth;
      const plateau_critical_depth a =
          critical_depth_plateau(tall, theta, sect45_joint, rock_unit_weight, bisect_tol);
      const plateau_critical_depth b =
          critical_depth_polygon(tall, 10, theta, sect45_joint, rock_unit_weight, bisect_tol);
      REQUIRE(a.exists);
      REQUIRE(b.exists);
      CHECK(a.mode == wedge_case::triangle);
      CHECK(b.mode == wedge_case::triangle);
      CHECK(std::abs(a.depth - eq9) < agree);
      CHECK(std::abs(b.depth - eq9) < agree);
      CHECK(a.iterations <= 200);
    }
  }
  SECTION("case 2 root is Eq. 13's, shallower than Eq. 9") {
    const plateau_slope wide = make_plateau_slope(45 * deg, 140, 40); // Z_L = 100 m
    const double theta = 60 * deg;
    const plateau_critical_depth a =
        critical_depth_plateau(wide, theta, sect45_joint, rock_unit_weight, bisect_tol);
    const plateau_critical_depth b =
        critical_depth_polygon(wide, 0, theta, sect45_joint, rock_unit_weight, bisect_tol);
    REQUIRE(a.exists);
    REQUIRE(b.exists);
    CHECK(a.mode == wedge_case::quadrilateral);
    CHECK(b.mode == wedge_case::quadrilateral);
    CHECK(std::abs(a.depth - b.depth) < agree);
    CHECK(a.depth < critical_depth_triangle(theta, sect45_joint, rock_unit_weight).depth);
    CHECK(factor_of_safety_quadrilateral(wide, theta, a.depth, sect45_joint, rock_unit_weight) ==
          Approx(1.0).margin(1e-6));
  }
  SECTION("Fig. 2's slope with Table 1's joint never reaches F = 1") {
    // With Y_L = 70 m and d = 20 m the wedge is cut short by the plateau and the back boundary;
    // Table 1's 52-72 m are Eq. 9's infinitely high slope, deeper than this 50 m slope.
    const plateau_slope fig2 = make_plateau_slope(45 * deg, 70, 20);
    for (double theta_deg : {60.0, 65.0, 70.0, 75.0}) {
      const plateau_critical_depth a =
          critical_depth_plateau(fig2, theta_deg * deg, sect45_joint, rock_unit_weight);
      const plateau_critical_depth b =
          critical_depth_polygon(fig2, 10, theta_deg * deg, sect45_joint, rock_unit_weight);
      CHECK_FALSE(a.exists);
      CHECK_FALSE(b.exists);
      CHECK_THAT(a.reason, Contains("stable on this plane at every depth"));
    }
  }
}

TEST_CASE("No critical depth when theta <= phi or theta <= alpha", "[lem]") {
  for (double theta_deg : {10.0, 29.0, 30.0}) {
    const critical_depth ds =
        critical_depth_triangle(theta_deg * deg, sect45_joint, rock_unit_weight);
    CHECK_FALSE(ds.exists);
    CHECK_THAT(ds.reason, Contains("theta <= phi: the slope never slides on this plane, no "
                                   "critical depth") &&
                              Contains("phi = 30 deg"));
  }
  const critical_depth steep_face =
      critical_depth_triangle(70 * deg, 65 * deg, sect45_joint, rock_unit_weight);
  CHECK_FALSE(steep_face.exists);
  CHECK_THAT(steep_face.reason, Contains("theta <= alpha") && Contains("does not daylight") &&
                                    Contains("alpha = 70 deg"));
  const critical_depth both =
      critical_depth_triangle(45 * deg, 20 * deg, sect45_joint, rock_unit_weight);
  CHECK_THAT(both.reason, Contains("theta <= phi") && Contains("theta <= alpha"));

  const plateau_slope fig2 = make_plateau_slope(45 * deg, 70, 20);
  const plateau_critical_depth p =
      critical_depth_plateau(fig2, 25 * deg, sect45_joint, rock_unit_weight);
  CHECK_FALSE(p.exists);
  CHECK(p.mode == wedge_case::none);
  CHECK_THAT(p.reason, Contains("theta <= phi"));
  CHECK_THAT(critical_depth_polygon(fig2, 10, 25 * deg, sect45_joint, rock_unit_weight).reason,
             Contains("theta <= phi"));

  // Cohesionless joint steeper than phi: slides at once, depth 0 said in words.
  const critical_depth loose = critical_depth_triangle(60 * deg, {0.0, 30 * deg}, rock_unit_weight);
  CHECK(loose.exists);
  CHECK(loose.depth == 0.0);
  CHECK_THAT(loose.reason, Contains("c = 0"));
}

TEST_CASE("Bad inputs throw invalid_parameter naming the value", "[lem]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const double g = rock_unit_weight;
  const joint_strength ok = sect45_joint;
  CHECK_THAT(thrown_message([&] { critical_depth_triangle(nan, ok, g); }), Contains("theta = nan"));
  CHECK_THAT(thrown_message([&] {
               critical_depth_triangle(60 * deg, {-1.0, 30 * deg}, g);
             }),
             Contains("strength.cohesion = -1"));
  CHECK_THAT(thrown_message([&] {
               critical_depth_triangle(60 * deg, {inf, 30 * deg}, g);
             }),
             Contains("strength.cohesion = inf"));
  CHECK_THAT(thrown_message([&] {
               critical_depth_triangle(60 * deg, {0.2e6, 90 * deg}, g);
             }),
             Contains("strength.friction_angle = 1.57"));
  CHECK_THAT(thrown_message([&] {
               critical_depth_triangle(60 * deg, {0.2e6, -0.1}, g);
             }),
             Contains("strength.friction_angle = -0.1"));
  CHECK_THAT(thrown_message([&] { critical_depth_triangle(60 * deg, ok, 0.0); }),
             Contains("unit_weight = 0"));
  CHECK_THAT(thrown_message([&] { critical_depth_triangle(60 * deg, ok, -26e3); }),
             Contains("unit_weight = -26000"));
  CHECK_THAT(thrown_message([&] { critical_depth_triangle(90 * deg, ok, g); }),
             Contains("theta = 1.57"));
  CHECK_THAT(thrown_message([&] { most_dangerous_theta(nan); }),
             Contains("strength.friction_angle = nan"));
  CHECK_THAT(thrown_message([&] { triangular_wedge_area(45 * deg, 40 * deg, 10); }),
             Contains("theta = 0.69") && Contains("must exceed alpha"));
  CHECK_THAT(thrown_message([&] { triangular_wedge_area(0.0, 40 * deg, 10); }),
             Contains("alpha = 0"));
  CHECK_THAT(thrown_message([&] { factor_of_safety_triangle(45 * deg, 60 * deg, -3, ok, g); }),
             Contains("depth = -3"));
  CHECK_THAT(thrown_message([&] { factor_of_safety_triangle_simplified(60 * deg, 0, ok, g); }),
             Contains("depth = 0"));

  const plateau_slope fig2 = make_plateau_slope(45 * deg, 70, 20);
  plateau_slope inconsistent = fig2;
  inconsistent.height = 60;
  CHECK_THAT(thrown_message([&] { sliding_case(inconsistent, 60 * deg, 10); }),
             Contains("slope.height = 60"));
  CHECK_THAT(thrown_message([&] { make_plateau_slope(45 * deg, 70, 70); }),
             Contains("slope.plateau = 70"));
  CHECK_THAT(thrown_message([&] { sliding_case(fig2, 60 * deg, 51); }), Contains("depth = 51"));
  CHECK_THAT(thrown_message([&] { critical_depth_plateau(fig2, 60 * deg, ok, g, 0.0); }),
             Contains("tolerance = 0"));
  CHECK_THAT(thrown_message([&] { excavated_section(fig2, -1, 10); }),
             Contains("base_thickness = -1"));

  const fdem::geometry::polygon two_points{{0, 0}, {1, 1}};
  CHECK_THAT(thrown_message([&] {
               wedge_above_plane(two_points, {{0, 0}, 60 * deg});
             }),
             Contains("section.size() = 2"));
  const fdem::geometry::polygon bad_vertex{{0, 0}, {1, 0}, {nan, 1}};
  CHECK_THAT(thrown_message([&] {
               wedge_above_plane(bad_vertex, {{0, 0}, 60 * deg});
             }),
             Contains("section vertex = nan"));
  const fdem::geometry::polygon square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  CHECK_THAT(thrown_message([&] {
               wedge_above_plane(square, {{0, 0}, -0.2});
             }),
             Contains("plane.theta = -0.2"));
  CHECK_THAT(thrown_message([&] {
               factor_of_safety_polygon(square, {{0, 2}, 60 * deg}, ok, g); // all rock below
             }),
             Contains("wedge.area = 0"));
}

TEST_CASE("A profile with air under the wedge is refused, not mis-measured", "[lem]") {
  // A bench: the plane exits on the lower step and re-enters the upper one.
  const fdem::geometry::polygon bench{{0, 0},   {40, 0},  {40, 30}, {25, 30},
                                      {25, 12}, {10, 12}, {0, 2}};
  const std::string message = thrown_message([&] { wedge_above_plane(bench, {{0, 2}, 30 * deg}); });
  CHECK_THAT(message, Contains("section = ") && Contains("single-wedge"));
}
