// Toppling on a rough incline (docs/MODEL.md sect. 3): with the corner rule a block of width b and
// height h topples at tan(beta) = b/h, a free column of n cubes at tan(beta) = 1/n; with the
// Gauss rule the same block topples at tan(beta) = b/(sqrt(3) h). Friction is high enough that
// nothing slides (phi = 80 deg, tan phi = 5.7 against tan beta <= 1), and c = sigma_t = 0 so
// that a lump point can lift (cohesion and tension would bond the block to its base).
//
// Bracket margins +/- 3 % in tan(beta). The thresholds are exact for the model, not only for a
// rigid block: the kinematics are small-displacement (lever arms stay those of the initial
// geometry, so there is no P-delta softening), and the resultant of point forces reaches the
// outermost lump point exactly when the inner point's force reaches zero. Below the threshold a
// static state exists with every point in compression; a sudden tilt's overshoot may lift the
// heel point for a while (it breaks at sigma_t = 0 but still carries compression when it closes
// again), which costs nothing. Above it the net overturning moment about the toe point is
// (tan(beta)/tan(beta*) - 1) W cos(beta) b/2, 3 % of the restoring one, enough to turn the block
// past the failure distance (10 % of its smallest side) well inside the step budget. A bracket
// this tight still separates the corner rule (26.6 deg for b/h = 1/2) from the Gauss rule
// (16.1 deg) by a factor of 5 in margin.
#include "core_scenes.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace core_scenes;

namespace {

constexpr double phi_rough = 80 * pi / 180;

// A fixed base (block 0) and a free column of n blocks of width b and height h (blocks 1..n).
template <class Space> std::vector<fdem::block_shape<Space>> column(int n, double b, double h) {
  std::vector<fdem::block_shape<Space>> s;
  if constexpr (Space::dim == 2) {
    s.push_back(rect(-5 * b, -1.0, 5 * b, 0.0));
    for (int k = 0; k < n; ++k)
      s.push_back(rect(-b / 2, k * h, b / 2, (k + 1) * h));
  } else {
    s.push_back(box(vec3(-5, -5 * b, -1.0), vec3(5, 5 * b, 0.0)));
    for (int k = 0; k < n; ++k)
      s.push_back(box(vec3(-0.5, -b / 2, k * h), vec3(0.5, b / 2, (k + 1) * h)));
  }
  return s;
}

struct outcome {
  fdem::relax_result r;
  std::vector<double> rotation; ///< about x, per free block (bottom to top)
  std::vector<double> drift;    ///< down-slope displacement per free block
};

template <class Space, class Rule>
outcome tilt(int n, double b, double h, double tan_beta, const Rule& rule) {
  fdem::model<Space> m(column<Space>(n, b, h), {joint(phi_rough, 0.0, 0.0)}, density, rule);
  m.fix(0);
  m.set_gravity(tilted_gravity(std::atan(tan_beta)));
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
  fdem::relax_options opt;
  // Local damping slows a toppling column of 4 to a creep (its heel points rattle, and Cundall
  // damping opposes each reversal of that vibration): at 3 % over the threshold it needs ~2e5
  // steps to reach the failure distance, at the edge of the default budget. 2D steps are cheap.
  opt.max_steps = 1000000;
  outcome o{fdem::relax(st, m, opt), {}, {}};
  for (int k = 1; k <= n; ++k) {
    o.rotation.push_back(m.rotation(k)(0));
    o.drift.push_back(-m.displacement(k)(Space::dim == 2 ? 0 : 1));
  }
  return o;
}

// Stable at 0.97 tan(beta*), failed at 1.03 tan(beta*).
template <class Space, class Rule>
void check_bracket(int n, double b, double h, double tan_star, const Rule& rule) {
  const serial_threads serial;
  for (const double factor : {0.97, 1.03}) {
    const auto o = tilt<Space>(n, b, h, factor * tan_star, rule);
    const auto& r = o.r;
    INFO(Space::name << ", " << Rule::name << " rule, column of " << n << " blocks " << b << " x "
                     << h << ": tan(beta) = " << factor << " x " << tan_star << " -> "
                     << fdem::to_string(r.verdict) << " after " << r.steps << " steps (" << r.reason
                     << ")");
    if (factor < 1) {
      CHECK(r.verdict == fdem::verdict::stable);
    } else {
      CHECK(r.verdict == fdem::verdict::failed);
      CHECK(!r.diverged);
      // Toppling, as one: the top block is among the moving ones; every block turns forward
      // (positive rotation about x tips the top toward -y) by the same angle to within 5 % (the
      // joints inside the column stay closed and only flex elastically), and the drift grows
      // with height as a rigid rotation about the toe would have it.
      CHECK(std::find(r.moving_blocks.begin(), r.moving_blocks.end(), n) != r.moving_blocks.end());
      for (int k = 0; k < n; ++k) {
        const auto q = static_cast<std::size_t>(k);
        CHECK(o.rotation[q] > 0);
        CHECK(o.rotation[q] == Approx(o.rotation.back()).epsilon(0.05));
        if (k > 0) CHECK(o.drift[q] > o.drift[q - 1]);
      }
    }
  }
}

} // namespace

TEST_CASE("corner rule: a block b x h topples at tan(beta) = b/h", "[toppling]") {
  SECTION("plane strain, b/h = 1/2") {
    check_bracket<fdem::plane_strain>(1, 1.0, 2.0, 0.5, fdem::corner_rule{});
  }
  SECTION("plane strain, b/h = 1/4 (docs/MODEL.md's 1 x 4: 14.04 deg)") {
    check_bracket<fdem::plane_strain>(1, 1.0, 4.0, 0.25, fdem::corner_rule{});
  }
  SECTION("3D, b/h = 1/2") { check_bracket<fdem::space_3d>(1, 1.0, 2.0, 0.5, fdem::corner_rule{}); }
}

TEST_CASE("corner rule: a free column of n cubes topples at tan(beta) = 1/n", "[toppling]") {
  // The bottom joint carries the whole column and is the first to reach its limit (joint k from
  // the top would need tan(beta) = 1/k), so the column turns as one about the base's toe.
  for (int n = 2; n <= 4; ++n) {
    DYNAMIC_SECTION("plane strain, n = " << n) {
      check_bracket<fdem::plane_strain>(n, 1.0, 1.0, 1.0 / n, fdem::corner_rule{});
    }
    DYNAMIC_SECTION("3D, n = " << n) {
      check_bracket<fdem::space_3d>(n, 1.0, 1.0, 1.0 / n, fdem::corner_rule{});
    }
  }
}

TEST_CASE("Gauss rule: the same block topples early, at tan(beta) = b/(sqrt(3) h)", "[toppling]") {
  // The outer Gauss point sits at b/(2 sqrt 3) from the centre: the resultant cannot go further.
  const double r3 = std::sqrt(3.0);
  SECTION("plane strain, b/h = 1/2") {
    check_bracket<fdem::plane_strain>(1, 1.0, 2.0, 0.5 / r3, fdem::gauss_rule{});
  }
  SECTION("3D, b/h = 1") {
    check_bracket<fdem::space_3d>(1, 1.0, 1.0, 1.0 / r3, fdem::gauss_rule{});
  }
}
