// Geometry: exact mass properties of polygons and polyhedra against closed forms, clipping by a
// plane against volumes worked by hand, and block generation (3D and plane strain, whole cells
// and clipped) against the domain's volume and the joint sets' planes.
#include <fdem/fdem.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <vector>

using fdem::geometry::vec2;
using fdem::geometry::vec3;

namespace {

constexpr double pi = 3.14159265358979323846;

// Round-off tolerance: every quantity below is a sum of a few dozen products of O(1..10)
// coordinates, so 1e-12 relative is three orders of magnitude above double epsilon and far
// below any real error (a wrong formula is off by O(1)).
constexpr double eps = 1e-12;

fdem::joint_set make_set(double dip_direction, double dip, double spacing, double offset = 0.0,
                         const char* name = "set") {
  fdem::joint_set s;
  s.dip_direction = dip_direction;
  s.dip = dip;
  s.spacing = spacing;
  s.offset = offset;
  s.name = name;
  return s;
}

// Three orthogonal sets: normals +x, +y, +z.
std::vector<fdem::joint_set> orthogonal_sets(double sx, double sy, double sz) {
  return {make_set(0.0, pi / 2, sx, 0.0, "x"), make_set(pi / 2, pi / 2, sy, 0.0, "y"),
          make_set(0.0, 0.0, sz, 0.0, "z")};
}

double total_volume(const fdem::rock_mass<fdem::space_3d>& rm) {
  double v = 0;
  for (const auto& b : rm.blocks)
    v += fdem::geometry::moments(b.body).volume;
  return v;
}

double total_area(const fdem::rock_mass<fdem::plane_strain>& rm) {
  double a = 0;
  for (const auto& b : rm.blocks)
    a += fdem::geometry::moments(b.outline).area;
  return a;
}

// Distance of x from the nearest plane of set s (planes n.p = offset + k spacing).
double distance_to_set(const fdem::joint_set& s, const vec3& x) {
  const double d = (s.normal().dot(x) - s.offset) / s.spacing;
  return std::abs(d - std::round(d)) * s.spacing;
}

// Distance of the 2D point p from the closed polygon boundary.
double distance_to_boundary(const fdem::geometry::polygon& poly, const vec2& p) {
  double best = 1e300;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    const vec2 ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

} // namespace

TEST_CASE("polygon moments: rectangle and right triangle", "[geometry]") {
  // Rectangle b x h far from the origin (the sums are shifted to the first vertex, so the
  // offset must not cost accuracy): area b h, Ixx = b h^3/12, Iyy = h b^3/12, Ixy = 0.
  const double b = 3.0, h = 2.0, y0 = 1000.0, z0 = -500.0;
  const auto m = fdem::geometry::moments(fdem::rectangle(y0, z0, y0 + b, z0 + h));
  CHECK(m.area == Approx(b * h).epsilon(eps));
  CHECK(m.centroid.x() == Approx(y0 + b / 2).epsilon(eps));
  CHECK(m.centroid.y() == Approx(z0 + h / 2).epsilon(eps));
  // 1e-9 relative here: the far offset (|p| ~ 1e3 against a size ~ 2) costs ~1e3 of eps.
  CHECK(m.i_xx == Approx(b * h * h * h / 12).epsilon(1e-9));
  CHECK(m.i_yy == Approx(h * b * b * b / 12).epsilon(1e-9));
  CHECK(std::abs(m.i_xy) < 1e-9 * b * h * b * h);

  // Right triangle (0,0), (b,0), (0,h): centroid (b/3, h/3), Ixx = b h^3/36, Iyy = h b^3/36,
  // Ixy = -b^2 h^2/72 about the centroid. Clockwise input gives the same (positive) area.
  fdem::geometry::polygon tri{{0, 0}, {b, 0}, {0, h}};
  for (int orient = 0; orient < 2; ++orient) {
    if (orient == 1) std::reverse(tri.begin(), tri.end());
    const auto t = fdem::geometry::moments(tri);
    CHECK(t.area == Approx(b * h / 2).epsilon(eps));
    CHECK(t.centroid.x() == Approx(b / 3).epsilon(eps));
    CHECK(t.centroid.y() == Approx(h / 3).epsilon(eps));
    CHECK(t.i_xx == Approx(b * h * h * h / 36).epsilon(eps));
    CHECK(t.i_yy == Approx(h * b * b * b / 36).epsilon(eps));
    CHECK(t.i_xy == Approx(-b * b * h * h / 72).epsilon(eps));
  }

  // A plane-strain block's polar moment about x: A (b^2 + h^2)/12.
  fdem::block_shape<fdem::plane_strain> s{fdem::rectangle(0, 0, b, h), {0, 0, 0, 0}};
  const auto p = fdem::properties(s);
  CHECK(p.measure == Approx(b * h).epsilon(eps));
  CHECK(p.inertia[0] == Approx(b * h * (b * b + h * h) / 12).epsilon(eps));
}

TEST_CASE("polygon clipping by a half-plane and convex intersection", "[geometry]") {
  const auto sq = fdem::rectangle(0, 0, 1, 1);
  // Keep y + z <= 1: the lower-left half of the unit square (area 1/2, centroid (1/3, 1/3)).
  const auto half = fdem::geometry::clip(sq, vec2(1, 1), 1.0);
  const auto m = fdem::geometry::moments(half);
  CHECK(m.area == Approx(0.5).epsilon(eps));
  CHECK(m.centroid.x() == Approx(1.0 / 3).epsilon(eps));
  // Two unit squares offset by (0.5, 0.25) overlap in a 0.5 x 0.75 rectangle.
  const auto ov = fdem::geometry::intersect_convex(sq, fdem::rectangle(0.5, 0.25, 1.5, 1.25));
  CHECK(fdem::geometry::moments(ov).area == Approx(0.375).epsilon(eps));
  // Disjoint squares do not intersect.
  CHECK(fdem::geometry::intersect_convex(sq, fdem::rectangle(2, 0, 3, 1)).empty());
}

TEST_CASE("polygon convexity: a turn angle for given polygons, a dent depth for computed ones",
          "[geometry]") {
  using fdem::geometry::is_convex_ccw;
  using fdem::geometry::polygon;
  // Every value below is a power of two or a sum of a few, so every cross product is exact and
  // the dents are the closed forms named.
  const double d = std::ldexp(1.0, -30);
  // The unit square with a vertex at (1/2, d) on its bottom edge: a dent of depth d exactly
  // ((b - a) x (c - b) = -d over a chord of length 1), a turn of 4 d = 3.7e-9 rad.
  const polygon dent{{0, 0}, {0.5, d}, {1, 0}, {1, 1}, {0, 1}};
  CHECK_FALSE(is_convex_ccw(dent));
  CHECK_FALSE(is_convex_ccw(dent, d / 2));
  CHECK(is_convex_ccw(dent, 2 * d));
  // The same vertex pushed outward is convex at any tolerance; a collinear one is too.
  const polygon bulge{{0, 0}, {0.5, -d}, {1, 0}, {1, 1}, {0, 1}};
  CHECK(is_convex_ccw(bulge));
  CHECK(is_convex_ccw(bulge, 0.0));
  CHECK(is_convex_ccw(polygon{{0, 0}, {0.5, 0}, {1, 0}, {1, 1}, {0, 1}}, 0.0));
  // Clockwise is refused at any tolerance.
  CHECK_FALSE(is_convex_ccw(polygon{{0, 1}, {1, 1}, {1, 0}, {0, 0}}, 0.5));
  // A break point 2^-20 m from an edge's end and 2^-50 m inside the edge's line (4 epsilons of
  // the unit coordinates: a few times the rounding of a point computed there), as the general
  // cutter's trace breaks are (tests/test_fuzz_geometry.cpp): a turn of 2^-30 rad, which the
  // angle test refuses, and a dent of 2^-50 exactly, within a rounding tolerance of 64 epsilons.
  const double r = std::ldexp(1.0, -50);
  const polygon near_end{{0, 0}, {1 - std::ldexp(1.0, -20), r}, {1, 0}, {1, 1}, {0, 1}};
  CHECK_FALSE(is_convex_ccw(near_end));
  CHECK(is_convex_ccw(near_end, 64 * 2.2e-16));
  CHECK_FALSE(is_convex_ccw(near_end, r / 2));
}

TEST_CASE("polygon simplicity: the first crossing, touching or repeated vertex, edge by edge",
          "[geometry]") {
  using fdem::geometry::first_simplicity_defect;
  using fdem::geometry::polygon;
  using defect = fdem::geometry::simplicity_defect;
  // Integer coordinates: every cross product is exact, so each verdict is the exact one.
  CHECK_FALSE(first_simplicity_defect(polygon{{0, 0}, {10, 0}, {10, 10}, {0, 10}}));
  // A non-convex (benched) section is simple; its closing edge is adjacent to edge 0.
  CHECK_FALSE(
      first_simplicity_defect(polygon{{0, 0}, {20, 0}, {20, 20}, {10, 20}, {10, 10}, {0, 10}}));
  // The bow tie: edges 0 and 2 cross at (5, 5).
  const auto bow = first_simplicity_defect(polygon{{0, 0}, {10, 10}, {10, 0}, {0, 10}});
  REQUIRE(bow);
  CHECK(bow->kind == defect::crossing);
  CHECK((bow->i == 0 && bow->j == 2));
  // Vertex 4 lies on edge 1 ((10, 0)-(10, 10)): edges 1 and 3, 1 and 4 touch; 1 and 3 first.
  const auto touch = first_simplicity_defect(polygon{{0, 0}, {10, 0}, {10, 10}, {5, 10}, {10, 5}});
  REQUIRE(touch);
  CHECK(touch->kind == defect::touching);
  CHECK((touch->i == 1 && touch->j == 3));
  // A repeated vertex: edge 1 has zero length; reported as such, not as edges 0 and 2 touching.
  const auto rep = first_simplicity_defect(polygon{{0, 0}, {10, 0}, {10, 0}, {10, 10}, {0, 10}});
  REQUIRE(rep);
  CHECK(rep->kind == defect::repeated_vertex);
  CHECK(rep->i == 1);
  // The closing edge too (the last vertex repeats the first).
  const auto closing = first_simplicity_defect(polygon{{0, 0}, {10, 0}, {10, 10}, {0, 0}});
  REQUIRE(closing);
  CHECK(closing->kind == defect::repeated_vertex);
  CHECK(closing->i == 3);
}

TEST_CASE("polyhedron mass properties: cube, box, oblique parallelepiped", "[geometry]") {
  const std::array<vec3, 3> axes{vec3::UnitX(), vec3::UnitY(), vec3::UnitZ()};
  SECTION("cube of side L: V = L^3, I = m L^2/6") {
    const double L = 2.0;
    const auto ph =
        fdem::geometry::parallelepiped(axes, {1, 1, 1}, {1 + L, 1 + L, 1 + L}, {0, 1, 2});
    REQUIRE(ph.faces.size() == 6);
    const auto m = fdem::geometry::moments(ph);
    CHECK(m.volume == Approx(L * L * L).epsilon(eps));
    CHECK((m.centroid - vec3(2, 2, 2)).norm() < eps);
    const Eigen::Matrix3d I = m.inertia(1.0);
    const double expected = L * L * L * L * L / 6;
    CHECK((I - expected * Eigen::Matrix3d::Identity()).norm() < eps * expected);
  }
  SECTION("box a x b x c: I_xx = m (b^2 + c^2)/12, products zero") {
    const double a = 1.0, b = 2.0, c = 3.0, rho = 2650.0;
    const auto ph = fdem::geometry::parallelepiped(axes, {-5, 7, 0}, {-5 + a, 7 + b, c}, {0, 1, 2});
    const auto m = fdem::geometry::moments(ph);
    const double mass = rho * a * b * c;
    CHECK(m.volume == Approx(a * b * c).epsilon(eps));
    CHECK((m.centroid - vec3(-5 + a / 2, 7 + b / 2, c / 2)).norm() < eps * 10);
    const Eigen::Matrix3d I = m.inertia(rho);
    CHECK(I(0, 0) == Approx(mass * (b * b + c * c) / 12).epsilon(eps));
    CHECK(I(1, 1) == Approx(mass * (a * a + c * c) / 12).epsilon(eps));
    CHECK(I(2, 2) == Approx(mass * (a * a + b * b) / 12).epsilon(eps));
    CHECK(std::abs(I(0, 1)) + std::abs(I(0, 2)) + std::abs(I(1, 2)) < eps * mass * c * c);
    // The block-shape wrapper stores the same tensor in (xx, yy, zz, xy, xz, yz).
    const auto p = fdem::properties(fdem::block_shape<fdem::space_3d>{ph});
    CHECK(p.inertia[0] == Approx(I(0, 0) / rho).epsilon(eps));
    CHECK(p.inertia[2] == Approx(I(2, 2) / rho).epsilon(eps));
  }
  SECTION("oblique parallelepiped: V = s1 s2 s3 / |det N|, S = V/12 A A^T") {
    // Three non-orthogonal unit normals; the cell { lo_k <= n_k.x <= hi_k } is the affine image
    // x = c + A xi of the cube xi in [-1/2, 1/2]^3 with A = N^-1 diag(s), so V = |det A| and
    // int (x - c)(x - c)^T dV = V A A^T / 12.
    const std::array<vec3, 3> n{vec3(1, 0, 0), vec3(1, 1, 0).normalized(),
                                vec3(0.2, -0.3, 1).normalized()};
    const std::array<double, 3> lo{0.5, -1.0, 2.0}, s{1.0, 0.7, 1.3};
    const std::array<double, 3> hi{lo[0] + s[0], lo[1] + s[1], lo[2] + s[2]};
    Eigen::Matrix3d N;
    for (int k = 0; k < 3; ++k)
      N.row(k) = n[static_cast<std::size_t>(k)].transpose();
    const Eigen::Matrix3d A = N.inverse() * Eigen::Vector3d(s[0], s[1], s[2]).asDiagonal();
    const double V = s[0] * s[1] * s[2] / std::abs(N.determinant());
    const vec3 c = N.inverse() * vec3(lo[0] + s[0] / 2, lo[1] + s[1] / 2, lo[2] + s[2] / 2);
    const auto m = fdem::geometry::moments(fdem::geometry::parallelepiped(n, lo, hi, {0, 1, 2}));
    CHECK(m.volume == Approx(V).epsilon(eps));
    CHECK((m.centroid - c).norm() < eps * 10);
    const Eigen::Matrix3d S = V * A * A.transpose() / 12.0;
    CHECK((m.second_moment - S).norm() < eps * S.norm());
    // Every face is planar, outward (normal points away from the centroid) and its offset holds.
    const auto ph = fdem::geometry::parallelepiped(n, lo, hi, {0, 1, 2});
    for (const auto& f : ph.faces) {
      CHECK(f.normal.dot(f.loop[0] - c) > 0);
      for (const auto& v : f.loop)
        CHECK(std::abs(f.normal.dot(v) - f.offset) < eps * 10);
    }
  }
}

TEST_CASE("polyhedron clipping by a plane: volumes by hand", "[geometry]") {
  const std::array<vec3, 3> axes{vec3::UnitX(), vec3::UnitY(), vec3::UnitZ()};
  const auto cube = fdem::geometry::parallelepiped(axes, {0, 0, 0}, {1, 1, 1}, {0, 1, 2});
  const double tol = 1e-12;
  SECTION("x <= 0.3 keeps a 0.3 x 1 x 1 box with a tagged cap") {
    const auto p = fdem::geometry::clip(cube, vec3::UnitX(), 0.3, 7, tol);
    REQUIRE(p.faces.size() == 6);
    const auto m = fdem::geometry::moments(p);
    CHECK(m.volume == Approx(0.3).epsilon(eps));
    CHECK(m.centroid.x() == Approx(0.15).epsilon(eps));
    int caps = 0;
    for (const auto& f : p.faces)
      if (f.tag == 7) {
        ++caps;
        CHECK((f.normal - vec3::UnitX()).norm() < eps);
        CHECK(f.offset == Approx(0.3).epsilon(eps));
      }
    CHECK(caps == 1);
  }
  SECTION("x + y + z <= 1/2 keeps the corner tetrahedron: V = (1/2)^3/6, centroid 1/8") {
    const vec3 n(1, 1, 1);
    const auto p = fdem::geometry::clip(cube, n, 0.5, -1, tol);
    const auto m = fdem::geometry::moments(p);
    CHECK(m.volume == Approx(0.125 / 6).epsilon(eps));
    CHECK((m.centroid - vec3(0.125, 0.125, 0.125)).norm() < eps);
    // The complement keeps 1 - 1/48 with its centroid balancing the tetrahedron's.
    const auto q = fdem::geometry::clip(cube, -n, -0.5, -1, tol);
    const auto mq = fdem::geometry::moments(q);
    CHECK(mq.volume == Approx(1 - 0.125 / 6).epsilon(eps));
    const vec3 balance = mq.volume * mq.centroid + m.volume * m.centroid;
    CHECK((balance - vec3(0.5, 0.5, 0.5)).norm() < eps);
  }
  SECTION("x + y + z <= 3/2 through the centre: half the cube with a hexagonal cap") {
    const auto p = fdem::geometry::clip(cube, vec3(1, 1, 1), 1.5, 3, tol);
    const auto m = fdem::geometry::moments(p);
    CHECK(m.volume == Approx(0.5).epsilon(eps));
    bool hexagon = false;
    for (const auto& f : p.faces)
      if (f.tag == 3) hexagon = f.loop.size() == 6;
    CHECK(hexagon);
  }
  SECTION("a plane missing the cube keeps all or nothing") {
    CHECK(fdem::geometry::moments(fdem::geometry::clip(cube, vec3::UnitX(), 2.0, -1, tol)).volume ==
          Approx(1.0).epsilon(eps));
    CHECK(fdem::geometry::clip(cube, vec3::UnitX(), -1.0, -1, tol).faces.empty());
    // Touching the plane with one face only (x <= 0): nothing left.
    CHECK(fdem::geometry::clip(cube, vec3::UnitX(), 0.0, -1, tol).faces.empty());
  }
}

TEST_CASE("3D generation: a box cut by three orthogonal sets", "[geometry][generation]") {
  // Domain [0, 4] x [0, 3] x [0, 2] (x, y, z), sets spaced 1 in x, 1 in y, 0.5 in z: the
  // lattice fits exactly, 4 * 3 * 4 = 48 cells of volume 0.5 each.
  fdem::prism_domain dom{fdem::rectangle(0, 0, 3, 2), 4.0};
  const auto rm = fdem::generate_3d(orthogonal_sets(1.0, 1.0, 0.5), dom);
  CHECK(rm.blocks.size() == 48);
  for (const auto& b : rm.blocks)
    CHECK(fdem::geometry::moments(b.body).volume == Approx(0.5).epsilon(1e-9));
  CHECK(total_volume(rm) == Approx(24.0).epsilon(1e-9));
  // Every face carries the set whose plane it lies on.
  for (const auto& b : rm.blocks)
    for (const auto& f : b.body.faces) {
      REQUIRE(f.tag >= 0);
      CHECK(distance_to_set(rm.sets[static_cast<std::size_t>(f.tag)], f.loop[0]) < 1e-9);
    }
}

TEST_CASE("3D generation with clipping conserves the domain volume", "[geometry][generation]") {
  // Oblique sets (the paper's three at theta = 60 deg) in a convex slope-like section; with
  // min_fraction = 0 no piece is dropped, so the pieces tile the prism exactly. Tolerance 1e-9
  // relative: the clipping tolerance is 1e-9 of the cell size per cut.
  const double theta = 60 * pi / 180;
  std::vector<fdem::joint_set> sets{make_set(3 * pi / 2, theta, 1.0, 0.1),
                                    make_set(pi / 2, pi / 2 - theta, 1.3, 0.2),
                                    make_set(0.0, pi / 2, 1.5, 0.0)};
  fdem::prism_domain dom{{{0, 0}, {6, 0}, {6, 4}, {3, 4}, {0, 1}}, 3.0};
  fdem::generation_options opt;
  opt.clip = true;
  opt.min_fraction = 0.0;
  const auto rm = fdem::generate_3d(sets, dom, opt);
  REQUIRE(rm.blocks.size() > 20);
  CHECK(total_volume(rm) == Approx(dom.area() * dom.length_x).epsilon(1e-9));
  // Each face lies on a plane of its set, or on the domain boundary when untagged (-1).
  for (const auto& b : rm.blocks)
    for (const auto& f : b.body.faces) {
      const vec3 mid = [&] {
        vec3 s = vec3::Zero();
        for (const auto& v : f.loop)
          s += v;
        return vec3(s / static_cast<double>(f.loop.size()));
      }();
      if (f.tag >= 0) {
        CHECK(distance_to_set(rm.sets[static_cast<std::size_t>(f.tag)], mid) < 1e-9);
      } else {
        const double dx = std::min(std::abs(mid.x()), std::abs(mid.x() - dom.length_x));
        const double ds = distance_to_boundary(dom.section, vec2(mid.y(), mid.z()));
        CHECK(std::min(dx, ds) < 1e-9);
      }
    }
  // Keeping whole cells by centroid instead gives whole cells only, each of the full volume.
  const auto whole = fdem::generate_3d(sets, dom);
  Eigen::Matrix3d N;
  for (int k = 0; k < 3; ++k)
    N.row(k) = sets[static_cast<std::size_t>(k)].normal().transpose();
  const double cell = 1.0 * 1.3 * 1.5 / std::abs(N.determinant());
  for (const auto& b : whole.blocks)
    CHECK(fdem::geometry::moments(b.body).volume == Approx(cell).epsilon(1e-9));
}

TEST_CASE("plane-strain generation: whole cells and clipped pieces", "[geometry][generation]") {
  SECTION("a rectangle cut by two orthogonal sets") {
    // Section [0, 3] x [0, 2] with spacings 0.5 (y) and 1 (z): 6 x 2 = 12 cells; the set normal
    // to x is ignored by plane strain.
    fdem::prism_domain dom{fdem::rectangle(0, 0, 3, 2), 1.0};
    const auto rm = fdem::generate_plane_strain(orthogonal_sets(1.0, 0.5, 1.0), dom);
    CHECK(rm.blocks.size() == 12);
    CHECK(total_area(rm) == Approx(6.0).epsilon(1e-9));
    for (const auto& b : rm.blocks) {
      CHECK(fdem::geometry::is_convex_ccw(b.outline));
      CHECK(fdem::geometry::moments(b.outline).area == Approx(0.5).epsilon(1e-9));
    }
  }
  SECTION("oblique sets clipped to a slope section conserve its area, tags on their planes") {
    const double theta = 55 * pi / 180;
    std::vector<fdem::joint_set> sets{make_set(3 * pi / 2, theta, 0.8, 0.05),
                                      make_set(pi / 2, pi / 2 - theta, 1.1, 0.3),
                                      make_set(0.0, pi / 2, 1.0)};
    fdem::prism_domain dom{{{0, 0}, {7, 0}, {7, 5}, {4, 5}, {0, 1}}, 1.0};
    fdem::generation_options opt;
    opt.clip = true;
    opt.min_fraction = 0.0;
    const auto rm = fdem::generate_plane_strain(sets, dom, opt);
    REQUIRE(rm.blocks.size() > 20);
    CHECK(total_area(rm) == Approx(dom.area()).epsilon(1e-9));
    for (const auto& b : rm.blocks) {
      REQUIRE(b.edge_tag.size() == b.outline.size());
      CHECK(fdem::geometry::is_convex_ccw(b.outline));
      for (std::size_t e = 0; e < b.outline.size(); ++e) {
        const vec2 mid = 0.5 * (b.outline[e] + b.outline[(e + 1) % b.outline.size()]);
        if (b.edge_tag[e] >= 0) {
          const auto& s = rm.sets[static_cast<std::size_t>(b.edge_tag[e])];
          CHECK(distance_to_set(s, vec3(0.0, mid.x(), mid.y())) < 1e-9);
        } else {
          CHECK(distance_to_boundary(dom.section, mid) < 1e-9);
        }
      }
    }
  }
}
