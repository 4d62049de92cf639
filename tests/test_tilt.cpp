// The tilt table (Sect. 5) through the tilting path of fdem/integrate/tilt.hpp: the closed forms
// of a single block (slides at tan beta = tan phi + c A / (W cos beta)) and of a free column
// (topples at tan beta = b/h when b/h < tan phi), then the failure modes of Table 2's five cases.
//
// Why the closed forms are sharp here: a rigid block on the corner rule's two lump points slides
// exactly at the Coulomb threshold and topples exactly when the resultant reaches the toe point
// (test_incline.cpp, test_toppling.cpp). The march steps beta by 0.1 deg, so the first failed
// angle must be the first multiple of 0.1 deg above the threshold and the last stable one the
// multiple below it: no tolerance beyond the schedule's own step.
#include "core_scenes.hpp"

#include <fdem/integrate/tilt.hpp>
#include <fdem/scene/tilt_table.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using core_scenes::pi;
using core_scenes::serial_threads;

namespace {

constexpr double to_deg = 180 / pi;

using stepper = fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping>;

fdem::tilt_options schedule(double start_deg, double coarse_deg, double resolution_deg) {
  fdem::tilt_options t;
  t.start = fdem::deg(start_deg);
  t.coarse_step = fdem::deg(coarse_deg);
  t.resolution = fdem::deg(resolution_deg);
  t.relax.max_steps = 400000;
  t.relax.energy_window_steps = 1000;
  return t;
}

// One part of `length` and `height` of blocks `b` x `h`, persistent joints.
fdem::tilt_slope single_part(double b, double h, double length, double height) {
  fdem::tilt_slope s;
  s.interface = fdem::tilt_interface();
  s.front.block_length = b;
  s.front.block_height = h;
  s.front.length = length;
  s.height = height;
  return s;
}

// The first multiple of `step` strictly above x (angles in degrees).
double first_above(double x, double step) { return (std::floor(x / step + 1e-9) + 1) * step; }

} // namespace

TEST_CASE("a single block slides at beta = phi: c = 2.14 Pa adds 0.04 deg", "[tilt]") {
  const serial_threads serial;
  // A big block 0.2 x 0.1 m in plane strain: W = rho g b h = 520 N/m, A = 0.2 m^2/m, so
  // c A / W = 0.43 / 520 = 8.2e-4, and sin(beta* - phi) = c A cos(phi) / W gives
  // beta* - phi = 4.2e-2 deg. In 3D it is the same ratio: 0.0214 N on a medium block's 0.01 m^2
  // base against its 26 N weight, 0.043 N on a big block's 0.02 m^2 against 52 N (c A / W =
  // c / (rho g h), whatever the base). Below the 0.1 deg resolution: c ~ 0 in Sect. 5.
  const auto s = single_part(0.2, 0.1, 0.2, 0.1);
  const double W = s.density * 9.81 * 0.2 * 0.1, cA = s.interface.cohesion * 0.2;
  const double phi = s.interface.friction_angle;
  const double beta_star = phi + std::asin(cA * std::cos(phi) / W);
  CHECK((beta_star - phi) * to_deg == Approx(0.042).margin(0.002));
  auto m = fdem::build_tilt_model(s);
  stepper st;
  const auto r = fdem::tilt_until_failure(st, m, schedule(20, 1, 0.1));
  INFO("beta* = " << beta_star * to_deg << " deg, first failed " << r.failure_angle * to_deg
                  << ", last stable " << r.last_stable * to_deg << " (" << r.reason << ")");
  REQUIRE(r.failed);
  CHECK(r.failure_angle * to_deg == Approx(first_above(beta_star * to_deg, 0.1)).margin(1e-6));
  CHECK(r.last_stable * to_deg == Approx(r.failure_angle * to_deg - 0.1).margin(1e-6));
  CHECK(r.kinematics.mode == fdem::failure_mode::sliding);
  CHECK(r.kinematics.motion[1] == fdem::block_motion::slides);
}

TEST_CASE("a free column b x h topples at tan(beta) = b/h through the tilting path", "[tilt]") {
  const serial_threads serial;
  // Three medium blocks 0.1 x 0.1 stacked: b/h = 1/3 < tan(26 deg) = 0.49, so it topples at
  // atan(1/3) = 18.43 deg before it can slide.
  auto m = fdem::build_tilt_model(single_part(0.1, 0.1, 0.1, 0.3));
  stepper st;
  const auto r = fdem::tilt_until_failure(st, m, schedule(0, 1, 0.1));
  const double beta_star = std::atan(1.0 / 3.0) * to_deg;
  INFO("beta* = " << beta_star << " deg, first failed " << r.failure_angle * to_deg << " ("
                  << r.reason << ")");
  REQUIRE(r.failed);
  CHECK(r.failure_angle * to_deg == Approx(first_above(beta_star, 0.1)).margin(1e-6));
  CHECK(r.kinematics.mode == fdem::failure_mode::toppling);
  for (int b = 1; b <= 3; ++b)
    CHECK(r.kinematics.motion[static_cast<std::size_t>(b)] == fdem::block_motion::rotates);
}

TEST_CASE("a squat column (b/h > tan phi) slides at phi instead", "[tilt]") {
  const serial_threads serial;
  // One block 0.2 x 0.3 stacked as three 0.2 x 0.1 blocks: b/h = 0.67 > tan phi = 0.49.
  auto m = fdem::build_tilt_model(single_part(0.2, 0.1, 0.2, 0.3));
  stepper st;
  const auto r = fdem::tilt_until_failure(st, m, schedule(20, 1, 0.1));
  REQUIRE(r.failed);
  // The bottom joint carries the whole column: c A / W is a third of the single block's.
  CHECK(r.failure_angle * to_deg == Approx(26.1).margin(1e-6));
  CHECK(r.kinematics.mode == fdem::failure_mode::sliding);
}

TEST_CASE("Table 2's cases fail in the paper's modes", "[tilt]") {
  const serial_threads serial;
  // Coarse schedule (0.5 deg) started a few degrees below each expectation, to stay fast; the
  // angle checks are the closed forms of each mechanism at that resolution.
  struct expectation {
    int number;
    double start_deg;
    fdem::failure_mode mode;
    double lo_deg, hi_deg; ///< where the first failed angle must lie
  };
  const double topple1 = std::atan(0.2 / 0.5) * to_deg, topple3 = std::atan(0.1 / 0.5) * to_deg;
  const expectation cases[] = {
      // 1, 3: five-block columns of the persistent grid topple as free columns (equal columns on
      // a flat table all reach b/h together: Goodman and Bray's thrust is zero there).
      {1, 19, fdem::failure_mode::toppling, topple1, topple1 + 0.5},
      {2, 23, fdem::failure_mode::sliding, 26, 26.5},
      {3, 8, fdem::failure_mode::toppling, topple3, topple3 + 0.5},
      {4, 23, fdem::failure_mode::sliding, 26, 26.5},
      // 5: the small columns alone would topple at atan(0.05 / 0.5) = 5.7 deg, the big blocks
      // alone slide at 26 deg; leaning on the big blocks, the columns push them off in between.
      {5, 10, fdem::failure_mode::combined, std::atan(0.1) * to_deg, 26}};
  for (const auto& c : cases) {
    DYNAMIC_SECTION("case " << c.number) {
      const auto s = fdem::paper_tilt_case(c.number);
      const auto blocks = fdem::build_tilt_blocks(s);
      auto m = fdem::build_tilt_model(s);
      stepper st;
      const auto r = fdem::tilt_until_failure(st, m, schedule(c.start_deg, 0.5, 0.5));
      INFO("case " << c.number << ": first failed " << r.failure_angle * to_deg << " deg, "
                   << fdem::to_string(r.kinematics.mode) << " (" << r.reason << ")");
      REQUIRE(r.failed);
      CHECK(r.kinematics.mode == c.mode);
      CHECK(r.failure_angle * to_deg > c.lo_deg);
      CHECK(r.failure_angle * to_deg <= c.hi_deg + 1e-9);
      if (c.number == 5) {
        // The front (big, stepped) blocks that move slide; most moving small blocks rotate.
        int small_rotating = 0, small_moving = 0;
        for (std::size_t b = 1; b < blocks.part.size(); ++b) {
          const auto mo = r.kinematics.motion[b];
          if (mo == fdem::block_motion::stays) continue;
          if (blocks.part[b] == 1) CHECK(mo == fdem::block_motion::slides);
          if (blocks.part[b] == 2) {
            ++small_moving;
            small_rotating += mo == fdem::block_motion::rotates;
          }
        }
        CHECK(small_rotating > small_moving / 2);
      }
    }
  }
}

TEST_CASE("tilt scenes and options refuse bad input with the key named", "[tilt]") {
  auto s = fdem::paper_tilt_case(2);
  s.height = 0.45;
  CHECK_THROWS_WITH(fdem::build_tilt_blocks(s), Catch::Contains("tilt_slope.front.block_height"));
  s = fdem::paper_tilt_case(2);
  s.front.length = 0.4; // a staircase of 5 layers needs 0.5 m of big blocks
  CHECK_THROWS_WITH(fdem::build_tilt_blocks(s), Catch::Contains("too short"));
  CHECK_THROWS_WITH(fdem::paper_tilt_case(6), Catch::Contains("1-5"));
  fdem::tilt_options t;
  t.resolution = 2 * t.coarse_step;
  CHECK_THROWS_WITH(t.validate(), Catch::Contains("tilt_options.resolution"));
}
