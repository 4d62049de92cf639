// A column of blocks under gravity: each joint carries the weight above it, Fn = (n - k) W, and
// closes by the weight above over kn A; the blocks settle by the sum of the closures below them.
#include "core_scenes.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace core_scenes;

namespace {

// Fixed base (block 0) and n free blocks of width b (depth 1 in 3D) and height h stacked on it,
// block k + 1 on block k: contact k joins block k and block k + 1.
template <class Space> std::vector<fdem::block_shape<Space>> stack(int n, double b, double h) {
  std::vector<fdem::block_shape<Space>> s;
  if constexpr (Space::dim == 2) {
    s.push_back(rect(-b / 2, -1.0, b / 2, 0.0));
    for (int k = 0; k < n; ++k)
      s.push_back(rect(-b / 2, k * h, b / 2, (k + 1) * h));
  } else {
    s.push_back(box(vec3(-0.5, -b / 2, -1.0), vec3(0.5, b / 2, 0.0)));
    for (int k = 0; k < n; ++k)
      s.push_back(box(vec3(-0.5, -b / 2, k * h), vec3(0.5, b / 2, (k + 1) * h)));
  }
  return s;
}

template <class Space, class Rule> void check_column(const Rule& rule) {
  const serial_threads serial;
  constexpr int D = Space::dim;
  const int n = 5;
  const double b = 2.0, h = 1.5, kn = 10e9;
  const double A = b, W = density * g * b * h; // per metre in plane strain, 1 m deep in 3D
  fdem::model<Space> m(stack<Space>(n, b, h), {fdem::paper_joint()}, density, rule);
  m.fix(0);
  REQUIRE(m.num_contacts() == n);
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
  fdem::relax_options opt;
  // 1e-10 of the mean weight left unbalanced on any block: each joint force is then within
  // n 1e-10 W of the weight above it, so 1e-7 relative below is 3 orders above what relax leaves.
  opt.tolerance = 1e-10;
  const auto r = fdem::relax(st, m, opt);
  REQUIRE(r.verdict == fdem::verdict::stable);
  const auto hv = m.hot_view();
  double settlement = 0.0;
  for (int k = 0; k < n; ++k) {
    INFO(Space::name << ", " << Rule::name << " rule, joint " << k);
    REQUIRE(m.contact_block_i(k) == k);
    REQUIRE(m.contact_block_j(k) == k + 1);
    const double above = (n - k) * W;
    // Force on the upper block: +z (compression pushes it away from the lower one), no shear,
    // no moment about the patch centroid.
    const double* f = hv.out_f + k * D;
    CHECK(f[D - 1] == Approx(above).epsilon(1e-7));
    for (int d = 0; d < D - 1; ++d)
      CHECK(std::abs(f[d]) < 1e-7 * above);
    for (int q = 0; q < Space::rot; ++q)
      CHECK(std::abs(hv.out_m[k * Space::rot + q]) < 1e-7 * above * b);
    // Closure: weight above over kn A, the same at every lump point (uniform compression).
    const double closure = above / (kn * A);
    for (int p = 0; p < Space::points; ++p)
      CHECK(-m.normal_opening(k, p) == Approx(closure).epsilon(1e-7));
    // Block k + 1 settles by the closures of joints 0..k.
    settlement += closure;
    CHECK(-m.displacement(k + 1)(D - 1) == Approx(settlement).epsilon(1e-7));
    CHECK(std::abs(m.rotation(k + 1)(0)) < 1e-7 * settlement / b);
  }
  // The bottom joint carries the whole column: rho g H A / (kn A) = rho g H / kn, H = n h.
  CHECK(-m.normal_opening(0, 0) == Approx(density * g * n * h / kn).epsilon(1e-7));
  // No point slips or breaks under pure compression.
  CHECK(m.slipping_points().empty());
  CHECK(m.broken_points().empty());
}

} // namespace

TEST_CASE("a column under gravity: joint forces and closures carry the weight above", "[elastic]") {
  SECTION("plane strain, corner rule") { check_column<fdem::plane_strain>(fdem::corner_rule{}); }
  SECTION("plane strain, Gauss rule") { check_column<fdem::plane_strain>(fdem::gauss_rule{}); }
  SECTION("3D, corner rule") { check_column<fdem::space_3d>(fdem::corner_rule{}); }
  SECTION("3D, Gauss rule") { check_column<fdem::space_3d>(fdem::gauss_rule{}); }
}
