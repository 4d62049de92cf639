// Property-based tests of block generation, contact detection and the first steps on random
// scenes (fuzz_scenes.hpp): every invariant below must hold for every seed. A failure prints
// "replay: FDEM_FUZZ_SEED=<seed>"; FDEM_FUZZ_CASES=N runs N cases instead of the default.
#include "fuzz_scenes.hpp"
#include "hard_support.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace {

using fdem::plane_strain;
using fdem::space_3d;
using fdem::geometry::vec2;
using fdem::geometry::vec3;

/// The face (edge in plane strain) planes of one block: outward unit normal, a vertex of the face
/// (distances are measured from it: a plane's offset far from the origin carries the normal's
/// rounding times the distance), its boundary, its measure (area or length) and its tag.
template <class Space> struct face_view;

template <> struct face_view<plane_strain> {
  vec2 normal, a, b; // edge a -> b
  double measure;
  int tag;
  std::vector<vec2> points() const { return {a, b}; }
  double distance(const vec2& p) const { return normal.dot(p - a); }
  bool contains(const vec2& p, double tol) const {
    const vec2 e = b - a;
    const double t = (p - a).dot(e) / e.squaredNorm();
    return std::abs(distance(p)) <= tol && t * e.norm() >= -tol && (t - 1) * e.norm() <= tol;
  }
};

template <> struct face_view<space_3d> {
  vec3 normal;
  std::vector<vec3> loop;
  double measure;
  int tag;
  const std::vector<vec3>& points() const { return loop; }
  double distance(const vec3& p) const { return normal.dot(p - loop[0]); }
  bool contains(const vec3& p, double tol) const {
    if (std::abs(distance(p)) > tol) return false;
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const vec3 e = loop[(i + 1) % loop.size()] - loop[i];
      // Counter-clockwise about the normal: the inside is to the left of each edge.
      if (normal.cross(e).normalized().dot(p - loop[i]) < -tol) return false;
    }
    return true;
  }
};

std::vector<face_view<plane_strain>> faces_of(const fdem::block_shape<plane_strain>& s) {
  std::vector<face_view<plane_strain>> out;
  for (std::size_t i = 0; i < s.outline.size(); ++i) {
    const vec2 a = s.outline[i], b = s.outline[(i + 1) % s.outline.size()];
    const vec2 e = b - a;
    if (e.norm() == 0) continue;
    const vec2 n = vec2(e.y(), -e.x()).normalized();
    out.push_back({n, a, b, e.norm(), s.edge_tag[i]});
  }
  return out;
}

std::vector<face_view<space_3d>> faces_of(const fdem::block_shape<space_3d>& s) {
  std::vector<face_view<space_3d>> out;
  for (const auto& f : s.body.faces) {
    vec3 area2 = vec3::Zero(); // twice the area vector (about a vertex: no far-origin rounding)
    for (std::size_t i = 0; i < f.loop.size(); ++i)
      area2 += (f.loop[i] - f.loop[0]).cross(f.loop[(i + 1) % f.loop.size()] - f.loop[0]);
    out.push_back({f.normal, f.loop, 0.5 * area2.dot(f.normal), f.tag});
  }
  return out;
}

/// The planes bounding the domain (outward normal in the model's coordinates, a point on it).
template <class Space>
std::vector<std::pair<Eigen::Matrix<double, Space::dim, 1>, Eigen::Matrix<double, Space::dim, 1>>>
domain_planes(const fdem::prism_domain& d) {
  std::vector<std::pair<Eigen::Matrix<double, Space::dim, 1>, Eigen::Matrix<double, Space::dim, 1>>>
      out;
  const auto& s = d.section;
  for (std::size_t e = 0; e < s.size(); ++e) {
    const vec2 a = s[e], b = s[(e + 1) % s.size()];
    const vec2 n = vec2(b.y() - a.y(), a.x() - b.x()).normalized();
    if constexpr (Space::dim == 2)
      out.emplace_back(n, a);
    else
      out.emplace_back(vec3(0, n.x(), n.y()), vec3(0, a.x(), a.y()));
  }
  if constexpr (Space::dim == 3) {
    out.emplace_back(-vec3::UnitX(), vec3::Zero());
    out.emplace_back(vec3::UnitX(), d.length_x * vec3::UnitX());
  }
  return out;
}

/// The domain's bounding box as a domain.
fdem::prism_domain bounding_box(const fdem::prism_domain& d) {
  vec2 lo = d.section[0], hi = d.section[0];
  for (const auto& v : d.section) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {fdem::rectangle(lo.x(), lo.y(), hi.x(), hi.y()), d.length_x};
}

/// Whether every vertex of face `f` lies on the plane `pl` (normal, point) within `tol`.
template <class Plane, class Face> bool on_plane(const Plane& pl, const Face& f, double tol) {
  const auto pts = f.points();
  return std::all_of(pts.begin(), pts.end(),
                     [&](const auto& v) { return std::abs(pl.first.dot(v - pl.second)) <= tol; });
}

/// A joint set's normal in the model's coordinates.
template <class Space> Eigen::Matrix<double, Space::dim, 1> model_normal(const fdem::joint_set& s) {
  const vec3 n = s.normal();
  if constexpr (Space::dim == 2)
    return vec2(n.y(), n.z());
  else
    return n;
}

/// Vertices of a block in model coordinates.
std::vector<vec2> vertices(const fdem::block_shape<plane_strain>& s) { return s.outline; }
std::vector<vec3> vertices(const fdem::block_shape<space_3d>& s) {
  std::vector<vec3> v;
  for (const auto& f : s.body.faces)
    v.insert(v.end(), f.loop.begin(), f.loop.end());
  return v;
}

/// Smallest principal value of a block's inertia over its largest (unit density).
double inertia_conditioning(const fdem::shape_properties<plane_strain>& p) {
  return p.inertia[0] > 0 ? 1.0 : p.inertia[0];
}
double inertia_conditioning(const fdem::shape_properties<space_3d>& p) {
  Eigen::Matrix3d t;
  t << p.inertia[0], p.inertia[3], p.inertia[4], p.inertia[3], p.inertia[1], p.inertia[5],
      p.inertia[4], p.inertia[5], p.inertia[2];
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(t).eigenvalues();
  return ev.maxCoeff() > 0 ? ev.minCoeff() / ev.maxCoeff() : -1.0;
}

fdem::rock_mass<plane_strain> generate(const fuzz::scene& sc, plane_strain) {
  return fdem::generate_plane_strain(sc.sets, sc.domain, sc.options);
}
fdem::rock_mass<space_3d> generate(const fuzz::scene& sc, space_3d) {
  return fdem::generate_3d(sc.sets, sc.domain, sc.options);
}

/// The joint sets that cut the model (in plane strain, those not normal to x).
template <class Space> std::vector<int> cutting_sets(const fuzz::scene& sc) {
  std::vector<int> out;
  for (std::size_t k = 0; k < sc.sets.size(); ++k)
    if (Space::dim == 3 || std::abs(sc.sets[k].normal().x()) < 0.5)
      out.push_back(static_cast<int>(k));
  return out;
}

/// Tallies over the run, printed once at the end.
struct tally {
  long cases = 0, blocks = 0, contacts = 0, steps = 0, empty = 0;
};

/// Every invariant on the blocks `rm` of one scene (Catch2 assertions). `general`: blocks of
/// the general cutter, whose faces tagged `sc.sets.size()` (rock bridges and the chords that
/// split a non-convex section) lie on no set's plane, whose blocks need not be whole cells, and
/// whose block pairs may meet on a plane in several patches (joint traces and rock bridges).
template <class Space>
void check_blocks(const fuzz::scene& sc, const fdem::rock_mass<Space>& rm,
                  const std::vector<fdem::joint_material>& materials, bool general, tally& t) {
  constexpr int D = Space::dim;
  using vec = Eigen::Matrix<double, D, 1>;
  const int intact_tag = general ? static_cast<int>(sc.sets.size()) : -2;
  ++t.cases;
  // Whole cells whose centroids all miss a thin domain, or clipped pieces all below
  // min_fraction of a cell (long needle cells of a near-parallel pair): nothing to check.
  if (rm.blocks.empty()) {
    REQUIRE_FALSE((sc.options.clip && sc.options.min_fraction == 0.0));
    ++t.empty;
    return;
  }
  const auto cut = cutting_sets<Space>(sc);
  REQUIRE((general || static_cast<int>(cut.size()) == D));
  double det = 1.0, cell = 1.0;
  if (!general) {
    Eigen::Matrix<double, D, D> m;
    for (int k = 0; k < D; ++k) {
      m.row(k) =
          model_normal<Space>(sc.sets[static_cast<std::size_t>(cut[static_cast<std::size_t>(k)])])
              .transpose();
      cell *= sc.sets[static_cast<std::size_t>(cut[static_cast<std::size_t>(k)])].spacing;
    }
    det = std::abs(m.determinant());
    cell /= det;
  }
  double finest = 1e300;
  for (int k : cut)
    finest = std::min(finest, sc.sets[static_cast<std::size_t>(k)].spacing);
  if (general) cell = std::pow(finest, D);
  const double cell_size = std::pow(cell, 1.0 / D);
  const double domain_measure = sc.domain.area() * (D == 3 ? sc.domain.length_x : 1.0);
  // The generator merges points within 1e-9 of a cell's size; 4x that covers a vertex kept just
  // outside a cut plane; plus the rounding of n . x (64 epsilons of the largest coordinate).
  double far = sc.domain.length_x;
  for (const auto& v : sc.domain.section)
    far = std::max(far, v.cwiseAbs().maxCoeff());
  // (The general cutter merges within 1e-9 of the domain's extent, at least 1e-9 m.)
  const double merge = general ? 1e-9 * std::max(far, 1.0) : 1e-9 * cell_size;
  const double rounding = 64 * 2.2e-16 * far;
  const double geo_tol = 4 * merge + rounding;
  // Vertices stored at absolute coordinates carry that rounding (64 epsilons of `far`); a measure
  // computed from them moves by it times surface / measure, at most D / (the finest spacing).
  const double far_rel = rounding * D / finest;
  // A vertex the cutters compute on an edge of a convex parent (a clipped point, a trace's break
  // point) is off that edge's line by its own rounding, an absolute distance of a few ulps of the
  // coordinates (`rounding` bounds it); the other vertices are the parent's own. So a block is
  // convex to that distance, not to an angle: is_convex_ccw's 1e-12 rad read seed 478's break
  // point, 4e-17 m off a 0.15 m joint trace next to its 2.9e-5 m rock bridge, as a concave turn
  // (the regression "fuzz: the general cutter's trace break points..." below).

  // --- blocks: convex, positive mass, positive-definite inertia, tags on their planes
  double sum = 0.0, surface = 0.0;
  for (std::size_t b = 0; b < rm.blocks.size(); ++b) {
    INFO("block " << b);
    const auto& shape = rm.blocks[b];
    const auto p = fdem::properties(shape);
    REQUIRE(std::isfinite(p.measure));
    REQUIRE(p.measure > 0);
    sum += p.measure;
    const double cond = inertia_conditioning(p);
    INFO("inertia: smallest / largest principal value " << cond);
    REQUIRE(cond > 1e-14); // positive definite and numerically so
    const auto faces = faces_of(shape);
    const auto verts = vertices(shape);
    if constexpr (D == 2) REQUIRE(fdem::geometry::is_convex_ccw(shape.outline, rounding));
    if constexpr (D == 3) REQUIRE(faces.size() >= 4);
    vec closure = vec::Zero();
    for (const auto& f : faces) {
      surface += f.measure;
      REQUIRE(f.measure > 0); // every face counter-clockwise about its outward normal
      closure += f.measure * f.normal;
      for (const auto& v : verts) { // convex: every vertex inside every face's plane
        INFO("vertex " << v.transpose() << " beyond face plane by " << f.distance(v));
        REQUIRE(f.distance(v) <= geo_tol);
      }
      if (f.tag == intact_tag) { // a rock bridge or a construction chord: any plane
      } else if (f.tag >= 0) {   // a joint face lies on a plane of its set
        INFO("face tag " << f.tag);
        REQUIRE(f.tag < static_cast<int>(sc.sets.size()));
        const auto& s = sc.sets[static_cast<std::size_t>(f.tag)];
        const vec n = model_normal<Space>(s);
        REQUIRE(std::abs(n.dot(f.normal)) > 1 - 1e-9);
        for (const auto& v : f.points()) {
          const double k = (n.dot(v) - s.offset) / s.spacing;
          REQUIRE(std::abs(k - std::round(k)) * s.spacing <= geo_tol);
        }
      } else { // a boundary face lies on the domain's boundary (the general cutter's whole
               // cells: on its bounding box)
        REQUIRE((sc.options.clip || general));
        const auto planes =
            domain_planes<Space>(sc.options.clip ? sc.domain : bounding_box(sc.domain));
        REQUIRE(std::any_of(planes.begin(), planes.end(), [&](const auto& pl) {
          return pl.first.dot(f.normal) > 1 - 1e-9 && on_plane(pl, f, geo_tol);
        }));
      }
    }
    INFO("faces do not close: sum of area vectors " << closure.transpose());
    if constexpr (D == 3) REQUIRE(closure.norm() <= 1e-9 * surface + geo_tol * cell_size);
    if (general) {
    } else if (!sc.options.clip) {
      INFO("a whole cell " << p.measure << " against " << cell);
      REQUIRE(std::abs(p.measure - cell) <= (1e-9 + far_rel) * cell);
    } else {
      REQUIRE(p.measure >= sc.options.min_fraction * cell * (1 - 1e-12));
    }
  }

  // --- volumes sum to the domain's
  const double tube =
      geo_tol * (surface + 2 * domain_measure / cell_size) + (general ? 16 * merge * surface : 0);
  if (sc.options.clip && sc.options.min_fraction == 0.0) {
    // Clipping moves each vertex by at most the merge tolerance (each block's measure by at most
    // that times its surface) and drops slivers thinner than it (inside a band of that width
    // along the domain's boundary, bounded by 2 domain_measure / cell_size of surface per cell
    // size); plus round-off of 1e-12 of the sum and the far-from-origin rounding.
    INFO("sum of block measures " << sum << " against the domain's " << domain_measure << "; bound "
                                  << tube + (1e-12 + far_rel) * domain_measure);
    REQUIRE(std::abs(sum - domain_measure) <= tube + (1e-12 + far_rel) * domain_measure);
  } else if (sc.options.clip) {
    REQUIRE(sum <= domain_measure + tube + (1e-12 + far_rel) * domain_measure);
  } else {
    // Whole cells kept by centroid differ from the domain only within a cell diameter of its
    // boundary: at most that band's measure (a tube of radius r around the boundary).
    const double r = [&] {
      double worst = 0;
      for (const auto& s : rm.blocks) {
        const auto bb = fdem::shape_bounds(s);
        worst = std::max(worst, (bb.hi - bb.lo).norm());
      }
      return worst;
    }();
    double perimeter = 0;
    const auto& sec = sc.domain.section;
    for (std::size_t e = 0; e < sec.size(); ++e)
      perimeter += (sec[(e + 1) % sec.size()] - sec[e]).norm();
    const double band =
        D == 2 ? 2 * r * perimeter + fuzz::pi * r * r
               : 2 * r * (2 * sc.domain.area() + perimeter * sc.domain.length_x) +
                     fuzz::pi * r * r *
                         (2 * perimeter + static_cast<double>(sec.size()) * sc.domain.length_x) +
                     4.2 * r * r * r * 2 * static_cast<double>(sec.size());
    INFO("sum of whole cells " << sum << " against the domain's " << domain_measure << "; band "
                               << band);
    REQUIRE(std::abs(sum - domain_measure) <= band);
  }
  t.blocks += static_cast<long>(rm.blocks.size());

  // --- contacts
  const fdem::detection_options det_opt{};
  const auto patches = fdem::detect_contacts(rm.blocks, det_opt);
  const double median = fdem::detail::median_extent(rm.blocks);
  const double tol = det_opt.plane_tolerance * median; // detection's own coplanarity tolerance
  std::vector<std::vector<face_view<Space>>> faces(rm.blocks.size());
  std::vector<vec> centroid(rm.blocks.size());
  for (std::size_t b = 0; b < rm.blocks.size(); ++b) {
    faces[b] = faces_of(rm.blocks[b]);
    centroid[b] = fdem::properties(rm.blocks[b]).centroid;
  }
  std::map<std::pair<int, std::size_t>, double> covered; // (block, face) -> contact area
  // The face of block b along n that holds the point `on` (coplanar faces: the one holding it).
  auto face_of = [&](int b, const vec& n, const vec& on) {
    const auto& fs = faces[static_cast<std::size_t>(b)];
    for (std::size_t f = 0; f < fs.size(); ++f)
      if (fs[f].normal.dot(n) > 1 - 1e-9 && fs[f].contains(on, tol)) return static_cast<long>(f);
    return -1L;
  };
  std::vector<std::pair<long, long>> pair_faces; // faces of the previous patches of this pair
  for (std::size_t c = 0; c < patches.size(); ++c) {
    const auto& p = patches[c];
    INFO("contact " << c << " between blocks " << p.a << " and " << p.b);
    REQUIRE(p.a >= 0);
    REQUIRE(p.a < p.b); // two different blocks, each pair in one order
    REQUIRE(p.b < static_cast<int>(rm.blocks.size()));
    // Listed once: detection sorts by pair, and a convex pair meets in one plane (in one patch
    // per pair of coplanar faces for the general cutter).
    const bool same_pair =
        c > 0 && std::make_pair(patches[c - 1].a, patches[c - 1].b) == std::make_pair(p.a, p.b);
    if (c > 0 && !same_pair)
      REQUIRE(std::make_pair(patches[c - 1].a, patches[c - 1].b) < std::make_pair(p.a, p.b));
    if (!general) REQUIRE_FALSE(same_pair);
    if (!same_pair) pair_faces.clear();
    REQUIRE(std::abs(p.normal.norm() - 1) <= 1e-12);
    REQUIRE(p.normal.dot(centroid[static_cast<std::size_t>(p.b)] -
                         centroid[static_cast<std::size_t>(p.a)]) > 0);
    REQUIRE(p.area > 0);
    // Opposite normals on one plane (no gap): a face of a along n, a face of b along -n.
    const long fa = face_of(p.a, p.normal, p.centroid), fb = face_of(p.b, -p.normal, p.centroid);
    REQUIRE(fa >= 0);
    REQUIRE(fb >= 0);
    REQUIRE(std::find(pair_faces.begin(), pair_faces.end(), std::make_pair(fa, fb)) ==
            pair_faces.end());
    pair_faces.emplace_back(fa, fb);
    const auto& face_a = faces[static_cast<std::size_t>(p.a)][static_cast<std::size_t>(fa)];
    const auto& face_b = faces[static_cast<std::size_t>(p.b)][static_cast<std::size_t>(fb)];
    for (const auto& v : face_b.points())
      REQUIRE(std::abs(face_a.distance(v)) <= tol);
    covered[{p.a, static_cast<std::size_t>(fa)}] += p.area;
    covered[{p.b, static_cast<std::size_t>(fb)}] += p.area;
    // The patch lies inside both faces.
    for (const auto& o : p.outline) {
      vec w;
      if constexpr (D == 2)
        w = p.centroid + o.x() * p.tangent;
      else
        w = p.centroid + o.x() * p.tangent + o.y() * p.normal.cross(p.tangent);
      INFO("patch vertex " << w.transpose());
      REQUIRE(face_a.contains(w, tol));
      REQUIRE(face_b.contains(w, tol));
    }
    REQUIRE(p.area <= std::min(face_a.measure, face_b.measure) * (1 + 1e-9) + tol * median);
  }
  // Coverage: with every piece kept, each face inside the domain is all contact (a tiling has no
  // hole); patches below detection's smallest area (min_area_fraction of the median size) are
  // the only ones that may go missing.
  if (sc.options.clip && sc.options.min_fraction == 0.0) {
    const double min_area = det_opt.min_area_fraction * (D == 3 ? median * median : median);
    const auto planes = domain_planes<Space>(sc.domain);
    for (std::size_t b = 0; b < rm.blocks.size(); ++b)
      for (std::size_t f = 0; f < faces[b].size(); ++f) {
        const auto& fv = faces[b][f];
        const bool boundary = std::any_of(planes.begin(), planes.end(), [&](const auto& pl) {
          return pl.first.dot(fv.normal) > 1 - 1e-9 && on_plane(pl, fv, tol);
        });
        if (boundary) continue;
        const double got =
            covered.count({static_cast<int>(b), f}) ? covered[{static_cast<int>(b), f}] : 0.0;
        INFO("block " << b << " face " << f << " (tag " << fv.tag << "): area " << fv.measure
                      << ", in contact " << got);
        REQUIRE(std::abs(got - fv.measure) <= 1e-6 * fv.measure + 8 * min_area + tol * median);
      }
  }
  t.contacts += static_cast<long>(patches.size());

  // --- the model: the same contacts, lump points inside the patch, areas summing to it
  fdem::model<Space> m(rm.blocks, materials, 2650.0);
  REQUIRE(m.num_contacts() == static_cast<int>(patches.size()));
  for (int c = 0; c < m.num_contacts(); ++c) {
    const auto& p = patches[static_cast<std::size_t>(c)];
    REQUIRE(m.contact_block_i(c) == p.a);
    REQUIRE(m.contact_block_j(c) == p.b);
    double area = 0;
    const long fa = face_of(p.a, p.normal, p.centroid), fb = face_of(p.b, -p.normal, p.centroid);
    for (int k = 0; k < Space::points; ++k) {
      INFO("contact " << c << " lump point " << k << " at " << m.point_position(c, k).transpose());
      REQUIRE(m.point_area(c, k) >= 0);
      area += m.point_area(c, k);
      REQUIRE(faces[static_cast<std::size_t>(p.a)][static_cast<std::size_t>(fa)].contains(
          m.point_position(c, k), tol));
      REQUIRE(faces[static_cast<std::size_t>(p.b)][static_cast<std::size_t>(fb)].contains(
          m.point_position(c, k), tol));
    }
    INFO("contact " << c << ": lump-point areas " << area << " against the patch's " << p.area);
    REQUIRE(std::abs(area - p.area) <= 1e-12 * p.area);
  }
  for (int b = 0; b < m.num_blocks(); ++b)
    REQUIRE(m.real_mass(b) > 0);

  // --- an unexcavated model under gravity: 1,000 steps, finite, energy within the leapfrog bound
  double zmin = 1e300;
  for (const auto& s : rm.blocks)
    zmin = std::min(zmin, fdem::shape_bounds(s).lo(D - 1));
  std::vector<int> base;
  for (int b = 0; b < m.num_blocks(); ++b)
    if (fdem::shape_bounds(rm.blocks[static_cast<std::size_t>(b)]).lo(D - 1) <=
        zmin + 0.05 * cell_size)
      base.push_back(b);
  m.constrain_all(base, fdem::dof_all);
  hard::energy_checked_stepper<hard::local_stepper> st;
  const double dt = fdem::choose_time_step(m, fdem::relax_options{});
  REQUIRE(std::isfinite(dt));
  REQUIRE(dt > 0);
  st.reset();
  for (int k = 0; k < 50; ++k)
    st.do_steps(m, dt, 20);
  t.steps += 1000;
  hard::require_checked(st);
}

} // namespace

/// The lattice generators on a random scene.
template <class Space> void check_lattice(const fuzz::scene& sc, tally& t) {
  std::vector<fdem::joint_material> materials;
  for (const auto& s : sc.sets)
    materials.push_back(s.material);
  check_blocks<Space>(sc, generate(sc, Space{}), materials, false, t);
}

/// The general cutter on a random general scene.
template <class Space> void check_general(const fuzz::scene& sc, const fdem::scene& s, tally& t) {
  constexpr bool ps = Space::dim == 2;
  fdem::scene_blocks<Space> cut;
  try {
    cut = fdem::generate_scene_blocks<Space>(s);
  } catch (const fdem::invalid_parameter& e) {
    // A scene that keeps no block is refused saying why (tests/test_fuzz_regressions.cpp's
    // general-cutter fuzz defect). Unclipped: no whole cell's centroid lies in a section
    // thinner than a cell (as the lattice fuzz above allows), which clipped does cut.
    INFO(e.what());
    if (!s.clip) {
      REQUIRE(std::string(e.what()).find("scene.clip = false") != std::string::npos);
      fdem::scene clipped = s;
      clipped.clip = true;
      clipped.min_fraction = 0;
      REQUIRE_FALSE(fdem::generate_scene_blocks<Space>(clipped).blocks.blocks.empty());
      ++t.cases;
      ++t.empty;
      return;
    }
    // A lattice scene (persistent independent sets, a convex section) whose clipped pieces are
    // all below min_fraction of a lattice cell: every piece kept without the rule is below it.
    REQUIRE(fdem::lattice_scene(s, ps));
    REQUIRE(s.clip);
    REQUIRE(std::string(e.what()).find("scene.min_fraction") != std::string::npos);
    fdem::scene all = s;
    all.min_fraction = 0;
    const auto pieces = fdem::generate_scene_blocks<Space>(all);
    double cell = 1;
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    int r = 0;
    for (const auto& j : fdem::scene_joint_sets(s))
      if (!ps || !fdem::detail::normal_to_x(j)) {
        cell *= j.spacing;
        m.row(r++) = j.normal().transpose();
      }
    if (ps) m.row(2) = Eigen::RowVector3d::UnitX(); // the in-plane pair's determinant
    cell /= std::abs(m.determinant());
    for (const auto& b : pieces.blocks.blocks)
      REQUIRE(fdem::properties(b).measure < s.min_fraction * cell);
    ++t.cases;
    ++t.empty;
    return;
  }
  check_blocks<Space>(sc, cut.blocks, cut.materials, true, t);
}

TEST_CASE("fuzz: random scenes tile the domain, their contacts are sound, 1000 steps stay bounded",
          "[fuzz]") {
  hard::one_thread serial; // models of at most a few hundred blocks: one thread is fastest
  tally t;
  for (const std::uint64_t seed : fuzz::seeds(1, 300)) {
    const fuzz::scene sc = fuzz::random_scene(seed);
    INFO("replay: FDEM_FUZZ_SEED=" << seed << "  scene: " << sc.describe());
    if (sc.three_d)
      check_lattice<space_3d>(sc, t);
    else
      check_lattice<plane_strain>(sc, t);
  }
  std::printf("fuzz: %ld cases (%ld with no block), %ld blocks, %ld contacts, %ld steps\n", t.cases,
              t.empty, t.blocks, t.contacts, t.steps);
  CHECK(t.cases > 0);
}

TEST_CASE("fuzz: the general cutter (1-4 sets, non-convex sections, persistence) on random "
          "scenes: the same invariants",
          "[fuzz]") {
  hard::one_thread serial;
  tally t;
  for (const std::uint64_t seed : fuzz::seeds(1, 150)) {
    fdem::scene general;
    const fuzz::scene sc = fuzz::random_general_scene(seed, general);
    INFO("replay: FDEM_FUZZ_SEED=" << seed << "  scene: " << sc.describe());
    if (sc.three_d)
      check_general<space_3d>(sc, general, t);
    else
      check_general<plane_strain>(sc, general, t);
  }
  std::printf("fuzz (general cutter): %ld cases (%ld refused: no block), %ld blocks, %ld contacts, "
              "%ld steps\n",
              t.cases, t.empty, t.blocks, t.contacts, t.steps);
  CHECK(t.cases > 0);
}

TEST_CASE("fuzz: the general cutter's trace break points next to a short piece (21 seeds of "
          "478-1878) are convex to round-off: the same invariants",
          "[fuzz]") {
  // Found by FDEM_FUZZ_CASES=2000 of the case above: in plane strain, a
  // non-persistent set's edge is split into open trace and rock bridge at break points
  // a + (z - a) t (cut_plane_strain), each off the line a z by its own rounding: at most 0.47
  // epsilons of the largest coordinate over these seeds (seed 478's block 45: 4e-17 m, the
  // coordinates about 1 m). Next to a short piece (2.9e-5 m there; 2.9e-6 to 3e-3 m, 950 to
  // 7.4e4 merge tolerances over these seeds, so drop_thin_pieces keeps them by design) that is a
  // turn of up to 1.4e-11 rad, above is_convex_ccw's 1e-12, and the check of every block's
  // convexity failed. Every failing vertex is such a break point (its two edges carry different
  // tags). No double lies on a general line, so the cutter cannot place the point exactly on it;
  // and dropping the pieces an angle test cannot resolve (below about 1e-4 of the coordinates:
  // half an epsilon over 1e-12) would remove real trace and bridge lengths (1 cm on a 100 m
  // slope). The fix is the check's: a computed block is convex to a distance, its rounding
  // (check_blocks), which every block meets; the cutter and its blocks stay bit for bit as they
  // were.
  hard::one_thread serial;
  tally t;
  for (const std::uint64_t seed : {478,  601,  610,  653,  680,  733,  841,  916,  939,  969, 1001,
                                   1033, 1301, 1388, 1454, 1459, 1507, 1546, 1752, 1801, 1878}) {
    fdem::scene general;
    const fuzz::scene sc = fuzz::random_general_scene(seed, general);
    INFO("replay: FDEM_FUZZ_SEED=" << seed << "  scene: " << sc.describe());
    REQUIRE_FALSE(sc.three_d);
    const auto cut = fdem::generate_scene_blocks<plane_strain>(general);
    // The seed still makes the case: a block the angle test reads as concave (if the cutter or
    // the scene generator change, find new seeds with FDEM_FUZZ_CASES=2000 of the case above).
    CHECK(std::any_of(cut.blocks.blocks.begin(), cut.blocks.blocks.end(),
                      [](const auto& b) { return !fdem::geometry::is_convex_ccw(b.outline); }));
    check_blocks<plane_strain>(sc, cut.blocks, cut.materials, true, t);
  }
  CHECK(t.cases == 21);
}
