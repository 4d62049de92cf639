// Contact detection and lump points: a lattice has the closed-form number of contacts with whole
// faces as patches; stepped rows give partial patches and faces touching two neighbours; the
// corner and Gauss rules put their points where docs/MODEL.md sect. 3 says, with the area shares
// that keep area, centroid (and for Gauss, second moments) exact.
#include <fdem/fdem.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

using fdem::geometry::vec2;
using fdem::geometry::vec3;
using shape2 = fdem::block_shape<fdem::plane_strain>;
using shape3 = fdem::block_shape<fdem::space_3d>;

namespace {

// Round-off: coordinates are O(1..10) and every quantity a handful of operations on them.
constexpr double eps = 1e-12;

shape2 rect2(double y0, double z0, double y1, double z1, int tag = 0) {
  return {fdem::rectangle(y0, z0, y1, z1), {tag, tag, tag, tag}};
}

shape3 box3(const vec3& lo, const vec3& hi, int tag = 0) {
  return {fdem::geometry::parallelepiped({vec3::UnitX(), vec3::UnitY(), vec3::UnitZ()},
                                         {lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()},
                                         {tag, tag, tag})};
}

// Lattice of nx * ny * nz unit boxes of size (a, b, c), index = i + nx (j + ny k).
std::vector<shape3> lattice3(int nx, int ny, int nz, double a, double b, double c) {
  std::vector<shape3> s;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        s.push_back(box3(vec3(i * a, j * b, k * c), vec3((i + 1) * a, (j + 1) * b, (k + 1) * c)));
  return s;
}

std::vector<fdem::joint_material> one_material() { return {fdem::joint_material{}}; }

// Does `pts` contain p (within tol)?
template <class V> bool contains_point(const std::vector<V>& pts, const V& p, double tol) {
  return std::any_of(pts.begin(), pts.end(), [&](const V& q) { return (q - p).norm() < tol; });
}

} // namespace

TEST_CASE("a 3D lattice has the closed-form contacts, each a whole face", "[contacts]") {
  const int nx = 4, ny = 3, nz = 2;
  const double a = 1.0, b = 0.5, c = 2.0;
  fdem::model<fdem::space_3d> m(lattice3(nx, ny, nz, a, b, c), one_material(), 2650.0);
  // (nx-1) ny nz faces normal to x (area b c), nx (ny-1) nz normal to y (a c), nx ny (nz-1)
  // normal to z (a b).
  const int cx = (nx - 1) * ny * nz, cy = nx * (ny - 1) * nz, cz = nx * ny * (nz - 1);
  REQUIRE(m.num_contacts() == cx + cy + cz);
  int count[3] = {0, 0, 0};
  for (int q = 0; q < m.num_contacts(); ++q) {
    const int i = m.contact_block_i(q), j = m.contact_block_j(q);
    REQUIRE(i < j);
    const vec3 n = m.contact_normal(q);
    // The normal points from i to j along the lattice axis joining their centroids.
    const vec3 d = m.centroid(j) - m.centroid(i);
    CHECK((n - d.normalized()).norm() < eps);
    int axis;
    n.cwiseAbs().maxCoeff(&axis);
    ++count[axis];
    const double area = axis == 0 ? b * c : (axis == 1 ? a * c : a * b);
    double s = 0;
    for (int k = 0; k < 4; ++k)
      s += m.point_area(q, k);
    CHECK(s == Approx(area).epsilon(eps));
    // The patch centroid is the centre of the shared face.
    CHECK((m.contact_centroid(q) - 0.5 * (m.centroid(i) + m.centroid(j))).norm() < eps * 10);
  }
  CHECK(count[0] == cx);
  CHECK(count[1] == cy);
  CHECK(count[2] == cz);
}

TEST_CASE("a plane-strain lattice has the closed-form contacts", "[contacts]") {
  const int ny = 5, nz = 3;
  std::vector<shape2> s;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      s.push_back(rect2(j * 0.5, k * 1.0, (j + 1) * 0.5, (k + 1) * 1.0));
  fdem::model<fdem::plane_strain> m(s, one_material(), 2650.0);
  REQUIRE(m.num_contacts() == (ny - 1) * nz + ny * (nz - 1));
  for (int q = 0; q < m.num_contacts(); ++q) {
    const vec2 n = m.contact_normal(q);
    const bool vertical_face = std::abs(n.x()) > 0.5; // normal along y
    const double len = vertical_face ? 1.0 : 0.5;
    CHECK(m.point_area(q, 0) + m.point_area(q, 1) == Approx(len).epsilon(eps));
    const vec2 d = m.centroid(m.contact_block_j(q)) - m.centroid(m.contact_block_i(q));
    CHECK((n - d.normalized()).norm() < eps);
  }
}

TEST_CASE("stepped rows give partial patches; a face can touch two neighbours", "[contacts]") {
  // Bottom row [k, k+1] x [0, 1], top row shifted by half a block: [k+1/2, k+3/2] x [1, 2].
  // Top block k rests on bottom blocks k and k+1 (if any), 1/2 of its base on each: 2n - 1
  // vertical patches of length 1/2, and n - 1 full side patches in each row.
  const int n = 5;
  SECTION("plane strain") {
    std::vector<shape2> s;
    for (int k = 0; k < n; ++k)
      s.push_back(rect2(k, 0, k + 1, 1));
    for (int k = 0; k < n; ++k)
      s.push_back(rect2(k + 0.5, 1, k + 1.5, 2));
    const auto patches = fdem::detect_contacts(s);
    REQUIRE(patches.size() == static_cast<std::size_t>(2 * (n - 1) + 2 * n - 1));
    int vertical = 0;
    for (const auto& p : patches) {
      if (std::abs(p.normal.y()) > 0.5) { // a bed patch, normal +z from bottom to top
        ++vertical;
        CHECK(p.normal.y() == Approx(1.0).epsilon(eps));
        CHECK(p.area == Approx(0.5).epsilon(eps));
        // Its centroid is the middle of the overlap of [a, a+1] and [b+1/2, b+3/2].
        const double ya = p.a, yb = p.b - n + 0.5;
        const double mid = 0.5 * (std::max(ya, yb) + std::min(ya + 1, yb + 1));
        CHECK(p.centroid.x() == Approx(mid).epsilon(eps));
        CHECK(p.centroid.y() == Approx(1.0).epsilon(eps));
      } else {
        CHECK(p.area == Approx(1.0).epsilon(eps));
      }
    }
    CHECK(vertical == 2 * n - 1);
  }
  SECTION("3D, depth 1 along x") {
    std::vector<shape3> s;
    for (int k = 0; k < n; ++k)
      s.push_back(box3(vec3(0, k, 0), vec3(1, k + 1, 1)));
    for (int k = 0; k < n; ++k)
      s.push_back(box3(vec3(0, k + 0.5, 1), vec3(1, k + 1.5, 2)));
    const auto patches = fdem::detect_contacts(s);
    REQUIRE(patches.size() == static_cast<std::size_t>(2 * (n - 1) + 2 * n - 1));
    int vertical = 0;
    for (const auto& p : patches) {
      if (std::abs(p.normal.z()) > 0.5) {
        ++vertical;
        CHECK(p.area == Approx(0.5).epsilon(eps));
        CHECK(p.outline.size() == 4);
      } else {
        CHECK(p.area == Approx(1.0).epsilon(eps));
      }
    }
    CHECK(vertical == 2 * n - 1);
  }
  SECTION("a wide block on two narrow ones: two patches, one per neighbour") {
    std::vector<shape3> s{box3(vec3(0, 0, 0), vec3(1, 1, 1)), box3(vec3(0, 1, 0), vec3(1, 2, 1)),
                          box3(vec3(0, 0, 1), vec3(1, 2, 2))};
    fdem::model<fdem::space_3d> m(s, one_material(), 2650.0);
    REQUIRE(m.num_contacts() == 3); // 0-1 side by side, 0-2 and 1-2 under the wide block
    std::vector<vec3> centres;
    for (int q = 0; q < 3; ++q)
      if (m.contact_block_j(q) == 2) {
        centres.push_back(m.contact_centroid(q));
        double a = 0;
        for (int k = 0; k < 4; ++k)
          a += m.point_area(q, k);
        CHECK(a == Approx(1.0).epsilon(eps));
      }
    REQUIRE(centres.size() == 2);
    CHECK(contains_point(centres, vec3(0.5, 0.5, 1.0), 1e-12));
    CHECK(contains_point(centres, vec3(0.5, 1.5, 1.0), 1e-12));
  }
  SECTION("blocks a hair apart or merely touching along an edge are not in contact") {
    // A gap of 1e-3 of the block size is far above the coplanarity tolerance (1e-6); two
    // diagonal neighbours share only an edge (zero area).
    std::vector<shape3> s{
        box3(vec3(0, 0, 0), vec3(1, 1, 1)), box3(vec3(0, 0, 1.001), vec3(1, 1, 2.001)),
        box3(vec3(0, 1, 1.001), vec3(1, 2, 2.001)), box3(vec3(0, 1, -1), vec3(1, 2, 0))};
    CHECK(fdem::detect_contacts(s).size() == 1); // only the two upper blocks side by side
  }
}

TEST_CASE("contacts take the material of their joint set; untagged faces the last", "[contacts]") {
  // A bottom block tagged 1 under a top block tagged 1: material 1; beside it a block with
  // untagged faces (-1, a domain boundary): the tagged side's set wins, material 1 again.
  std::vector<shape2> s{rect2(0, 0, 1, 1, 1), rect2(0, 1, 1, 2, 1), rect2(1, 0, 2, 1, -1)};
  std::vector<fdem::joint_material> mats(3);
  fdem::model<fdem::plane_strain> m(s, mats, 2650.0);
  REQUIRE(m.num_contacts() == 2);
  for (int q = 0; q < 2; ++q)
    CHECK(m.contact_material(q) == 1);
  // Both faces untagged: the last material (2).
  std::vector<shape2> s2{rect2(0, 0, 1, 1, -1), rect2(1, 0, 2, 1, -1)};
  fdem::model<fdem::plane_strain> m2(s2, mats, 2650.0);
  REQUIRE(m2.num_contacts() == 1);
  CHECK(m2.contact_material(0) == 2);
}

TEST_CASE("lump points in plane strain: corner at the ends, Gauss at L/(2 sqrt 3)", "[lump]") {
  // A block of width 2 on a base: the bed patch runs from y = 0 to 2 at z = 1.
  std::vector<shape2> s{rect2(-1, 0, 3, 1), rect2(0, 1, 2, 2)};
  const double L = 2.0;
  {
    fdem::model<fdem::plane_strain> m(s, one_material(), 2650.0, fdem::corner_rule{});
    REQUIRE(m.num_contacts() == 1);
    std::vector<vec2> pts{m.point_position(0, 0), m.point_position(0, 1)};
    CHECK(contains_point(pts, vec2(0, 1), eps));
    CHECK(contains_point(pts, vec2(2, 1), eps));
    CHECK(m.point_area(0, 0) == Approx(L / 2).epsilon(eps));
    CHECK(m.point_area(0, 1) == Approx(L / 2).epsilon(eps));
  }
  {
    fdem::model<fdem::plane_strain> m(s, one_material(), 2650.0, fdem::gauss_rule{});
    const double h = L / (2 * std::sqrt(3.0));
    std::vector<vec2> pts{m.point_position(0, 0), m.point_position(0, 1)};
    CHECK(contains_point(pts, vec2(1 - h, 1), eps));
    CHECK(contains_point(pts, vec2(1 + h, 1), eps));
    // Second moment sum S a^2 = 2 (L/2) (L^2/12) = L^3/12 = int a^2 ds.
    double i2 = 0;
    for (int k = 0; k < 2; ++k)
      i2 += m.point_area(0, k) * (m.point_position(0, k) - vec2(1, 1)).squaredNorm();
    CHECK(i2 == Approx(L * L * L / 12).epsilon(eps));
  }
}

TEST_CASE("lump points in 3D: a rectangular patch, corner and Gauss rules", "[lump]") {
  // A 2 x 1 block (x, y) rotated by 30 deg about z resting on a big base: the patch is the
  // block's rotated base, so the principal axes are the block's sides, not the world axes.
  const double a = 2.0, b = 1.0, ang = 30.0 * 3.14159265358979323846 / 180.0;
  const vec3 e1(std::cos(ang), std::sin(ang), 0), e2(-std::sin(ang), std::cos(ang), 0);
  const std::array<vec3, 3> axes{e1, e2, vec3::UnitZ()};
  std::vector<shape3> s{
      box3(vec3(-5, -5, -1), vec3(5, 5, 0)),
      {fdem::geometry::parallelepiped(axes, {-a / 2, -b / 2, 0}, {a / 2, b / 2, 1}, {0, 0, 0})}};
  const double A = a * b;
  std::vector<vec3> corners;
  for (int i = -1; i <= 1; i += 2)
    for (int j = -1; j <= 1; j += 2)
      corners.push_back(0.5 * i * a * e1 + 0.5 * j * b * e2);
  SECTION("corner rule: the 4 vertices, A/4 each") {
    fdem::model<fdem::space_3d> m(s, one_material(), 2650.0, fdem::corner_rule{});
    REQUIRE(m.num_contacts() == 1);
    for (int k = 0; k < 4; ++k) {
      CHECK(contains_point(corners, m.point_position(0, k), 1e-12));
      CHECK(m.point_area(0, k) == Approx(A / 4).epsilon(eps));
    }
  }
  SECTION("Gauss rule: c +/- a/(2 sqrt 3) e1 +/- b/(2 sqrt 3) e2, A/4 each") {
    fdem::model<fdem::space_3d> m(s, one_material(), 2650.0, fdem::gauss_rule{});
    REQUIRE(m.num_contacts() == 1);
    const double r3 = 2 * std::sqrt(3.0);
    std::vector<vec3> gauss;
    for (int i = -1; i <= 1; i += 2)
      for (int j = -1; j <= 1; j += 2)
        gauss.push_back(i * a / r3 * e1 + j * b / r3 * e2);
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    for (int k = 0; k < 4; ++k) {
      const vec3 p = m.point_position(0, k);
      CHECK(contains_point(gauss, p, 1e-12));
      CHECK(m.point_area(0, k) == Approx(A / 4).epsilon(eps));
      second += m.point_area(0, k) * p * p.transpose();
    }
    // Second moments of the face: A a^2/12 along e1, A b^2/12 along e2.
    const Eigen::Matrix3d exact =
        A * a * a / 12 * e1 * e1.transpose() + A * b * b / 12 * e2 * e2.transpose();
    CHECK((second - exact).norm() < 1e-12);
  }
}

namespace {

// A patch with the given outline (any position): recentred on its centroid as detection does.
fdem::contact_patch<fdem::space_3d> patch_of(fdem::geometry::polygon poly) {
  const auto mo = fdem::geometry::moments(poly);
  for (auto& v : poly)
    v -= mo.centroid;
  fdem::contact_patch<fdem::space_3d> p;
  p.a = 0;
  p.b = 1;
  p.normal = vec3::UnitZ();
  p.tangent = vec3::UnitX();
  p.centroid = vec3::Zero();
  p.outline = poly;
  p.area = mo.area;
  return p;
}

// Checks a rule's points: area shares non-negative, summing to A, first moment zero (the
// centroid is exact); returns the points.
std::vector<vec2> check_area_and_centroid(const fdem::lump_points<fdem::space_3d>& lp, double A) {
  double sum = 0;
  vec2 first = vec2::Zero();
  std::vector<vec2> pts;
  for (std::size_t k = 0; k < 4; ++k) {
    CHECK(lp.area[k] >= 0);
    sum += lp.area[k];
    first += lp.area[k] * vec2(lp.a[k], lp.b[k]);
    pts.emplace_back(lp.a[k], lp.b[k]);
  }
  CHECK(sum == Approx(A).epsilon(eps));
  CHECK(first.norm() < eps * A);
  return pts;
}

} // namespace

TEST_CASE("lump points on non-parallelogram patches keep area and centroid", "[lump]") {
  SECTION("trapezoid: corner rule at its 4 vertices, Gauss exact to second moments") {
    // Bases 3 (z = 0) and 1 (z = 1), symmetric about its vertical axis, so that axis is
    // principal. Area 2, centroid height (1/3)(3 + 2 * 1)/(3 + 1) = 5/12.
    const auto p = patch_of({{-1.5, 0}, {1.5, 0}, {0.5, 1}, {-0.5, 1}});
    REQUIRE(p.area == Approx(2.0).epsilon(eps));
    const auto lp = fdem::corner_rule{}(p);
    const auto pts = check_area_and_centroid(lp, p.area);
    for (const auto& v : p.outline)
      CHECK(contains_point(pts, v, 1e-12));
    // The wide base's corners carry more than the narrow top's (the centroid sits low).
    double low = 0;
    for (std::size_t k = 0; k < 4; ++k)
      if (lp.b[k] < 0) low += lp.area[k];
    CHECK(low > 0.5 * p.area);
    const auto gp = fdem::gauss_rule{}(p);
    check_area_and_centroid(gp, p.area);
    const auto mo = fdem::geometry::moments(p.outline);
    double saa = 0, sbb = 0, sab = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      saa += gp.area[k] * gp.a[k] * gp.a[k];
      sbb += gp.area[k] * gp.b[k] * gp.b[k];
      sab += gp.area[k] * gp.a[k] * gp.b[k];
    }
    CHECK(saa == Approx(mo.i_yy).epsilon(eps)); // int a^2 dA (a along the first axis)
    CHECK(sbb == Approx(mo.i_xx).epsilon(eps));
    CHECK(std::abs(sab) < eps);
  }
  SECTION("triangle: 3 vertices plus the midpoint of its longest edge") {
    const auto p = patch_of({{0, 0}, {2, 0}, {0, 1}});
    const auto lp = fdem::corner_rule{}(p);
    const auto pts = check_area_and_centroid(lp, p.area);
    for (const auto& v : p.outline)
      CHECK(contains_point(pts, v, 1e-12));
    CHECK(contains_point(pts, vec2(0.5 * (p.outline[1] + p.outline[2])), 1e-12));
  }
  SECTION("pentagon (a clipped corner): 4 of its vertices, the largest quadrilateral") {
    const auto p = patch_of({{0, 0}, {2, 0}, {2, 1}, {0.2, 1}, {0, 0.8}});
    const auto lp = fdem::corner_rule{}(p);
    const auto pts = check_area_and_centroid(lp, p.area);
    int on_vertices = 0;
    for (const auto& q : pts)
      on_vertices += contains_point(p.outline, q, 1e-12) ? 1 : 0;
    CHECK(on_vertices == 4);
  }
}

namespace {

fdem::joint_set oblique_set(double dip_direction, double dip, double spacing, double offset) {
  fdem::joint_set s;
  s.dip_direction = dip_direction;
  s.dip = dip;
  s.spacing = spacing;
  s.offset = offset;
  return s;
}

} // namespace

TEST_CASE("a clipped rock mass: patches cover every joint face exactly once", "[contacts]") {
  // With clipping and min_fraction = 0 the pieces tile the domain, so every face made by a joint
  // set (tag >= 0) lies inside the domain and is covered by its neighbours' faces: the tagged
  // face area of all blocks is twice the total patch area (each patch covers one face of each
  // side). Boundary faces (tag -1) touch nothing. Tolerance 1e-9 relative: clipping merges
  // points at 1e-9 of the cell size.
  const double pi = 3.14159265358979323846, theta = 60 * pi / 180;
  const std::vector<fdem::joint_set> sets{oblique_set(4.9, theta, 1.0, 0.1),
                                          oblique_set(1.4, pi / 2 - theta, 0.8, 0.2),
                                          oblique_set(0.1, 1.4, 1.1, 0.3)};
  const fdem::prism_domain dom{{{0, 0}, {6, 0}, {6, 4}, {3, 4}, {0, 1}}, 3.0};
  fdem::generation_options opt;
  opt.clip = true;
  opt.min_fraction = 0.0;
  SECTION("3D") {
    const auto rm = fdem::generate_3d(sets, dom, opt);
    double tagged = 0;
    for (const auto& b : rm.blocks)
      for (const auto& f : b.body.faces)
        if (f.tag >= 0) {
          const auto basis = fdem::geometry::plane_basis(f.normal);
          tagged += fdem::geometry::moments(
                        fdem::geometry::project(f.loop, f.loop[0], basis[0], basis[1]))
                        .area;
        }
    const auto patches = fdem::detect_contacts(rm.blocks);
    double covered = 0;
    for (const auto& p : patches) {
      covered += p.area;
      CHECK(p.tag >= 0); // a patch lies on a joint, never on the boundary
    }
    INFO(rm.blocks.size() << " blocks, " << patches.size() << " patches");
    CHECK(covered == Approx(0.5 * tagged).epsilon(1e-9));
  }
  SECTION("plane strain") {
    const std::vector<fdem::joint_set> ps{oblique_set(1.5 * pi, theta, 0.7, 0.1),
                                          oblique_set(0.5 * pi, pi / 2 - theta, 0.6, 0.2)};
    const auto rm = fdem::generate_plane_strain(ps, dom, opt);
    double tagged = 0;
    for (const auto& b : rm.blocks)
      for (std::size_t e = 0; e < b.outline.size(); ++e)
        if (b.edge_tag[e] >= 0)
          tagged += (b.outline[(e + 1) % b.outline.size()] - b.outline[e]).norm();
    const auto patches = fdem::detect_contacts(rm.blocks);
    double covered = 0;
    for (const auto& p : patches)
      covered += p.area;
    INFO(rm.blocks.size() << " blocks, " << patches.size() << " patches");
    CHECK(covered == Approx(0.5 * tagged).epsilon(1e-9));
  }
}
