// Contact detection, once, on the initial geometry (the small-displacement assumption): coplanar
// opposite faces with positive overlap. Candidate pairs come from a uniform grid over the blocks'
// bounds, so the cost is O(N log N), never all pairs.
#pragma once

#include "fdem/blocks/block_shape.hpp"
#include "fdem/contact/patch.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/geometry/polygon.hpp"
#include "fdem/geometry/polyhedron.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace fdem {

/// Tolerances of contact detection, relative to the median block size.
struct detection_options {
  double plane_tolerance = 1e-6;   ///< coplanarity, as a fraction of the median block size
  double min_area_fraction = 1e-6; ///< smallest patch kept, fraction of the median size squared

  void validate() const {
    detail::require_non_negative("detection_options.plane_tolerance", plane_tolerance);
    detail::require_non_negative("detection_options.min_area_fraction", min_area_fraction);
  }
};

namespace detail {

template <class Space> double median_extent(const std::vector<block_shape<Space>>& shapes) {
  std::vector<double> ext;
  ext.reserve(shapes.size());
  for (const auto& s : shapes) {
    const auto b = shape_bounds(s);
    ext.push_back((b.hi - b.lo).maxCoeff());
  }
  if (ext.empty()) return 1.0;
  std::nth_element(ext.begin(), ext.begin() + static_cast<std::ptrdiff_t>(ext.size() / 2),
                   ext.end());
  return ext[ext.size() / 2];
}

/// Block pairs whose bounds overlap (within `tol`), sorted, each once with a < b.
template <class Space>
std::vector<std::pair<int, int>> candidate_pairs(const std::vector<block_shape<Space>>& shapes,
                                                 double cell, double tol) {
  constexpr int D = Space::dim;
  std::vector<bounds<Space>> bb;
  bb.reserve(shapes.size());
  for (const auto& s : shapes)
    bb.push_back(shape_bounds(s));
  std::vector<std::pair<std::uint64_t, int>> entries;
  auto key = [](const long* c) {
    std::uint64_t h = 1469598103934665603ull;
    for (int d = 0; d < D; ++d)
      h = (h ^ static_cast<std::uint64_t>(c[d])) * 1099511628211ull;
    return h;
  };
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    long lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (int d = 0; d < D; ++d) {
      lo[d] = static_cast<long>(std::floor((bb[i].lo(d) - tol) / cell));
      hi[d] = static_cast<long>(std::floor((bb[i].hi(d) + tol) / cell));
    }
    long c[3];
    for (c[0] = lo[0]; c[0] <= hi[0]; ++c[0])
      for (c[1] = lo[1]; c[1] <= hi[1]; ++c[1])
        for (c[2] = lo[2]; c[2] <= (D == 3 ? hi[2] : lo[2]); ++c[2])
          entries.emplace_back(key(c), static_cast<int>(i));
  }
  std::sort(entries.begin(), entries.end());
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t s = 0; s < entries.size();) {
    std::size_t e = s;
    while (e < entries.size() && entries[e].first == entries[s].first)
      ++e;
    for (std::size_t p = s; p < e; ++p)
      for (std::size_t q = p + 1; q < e; ++q) {
        const int a = entries[p].second, b = entries[q].second;
        bool overlap = true;
        for (int d = 0; d < D && overlap; ++d)
          overlap =
              bb[static_cast<std::size_t>(a)].lo(d) <=
                  bb[static_cast<std::size_t>(b)].hi(d) + tol &&
              bb[static_cast<std::size_t>(b)].lo(d) <= bb[static_cast<std::size_t>(a)].hi(d) + tol;
        if (overlap) pairs.emplace_back(std::min(a, b), std::max(a, b));
      }
    s = e;
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

inline int patch_tag(int ta, int tb) { return ta >= 0 ? ta : tb; }

inline void add_patches(const block_shape<plane_strain>& sa, const block_shape<plane_strain>& sb,
                        int a, int b, double tol, double min_area,
                        std::vector<contact_patch<plane_strain>>& out) {
  using geometry::vec2;
  const auto& pa = sa.outline;
  const auto& pb = sb.outline;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const vec2 p0 = pa[i], p1 = pa[(i + 1) % pa.size()];
    const vec2 ea = p1 - p0;
    const double la = ea.norm();
    if (la <= tol) continue;
    const vec2 na(ea.y() / la, -ea.x() / la); // outward normal of a CCW polygon's edge
    for (std::size_t j = 0; j < pb.size(); ++j) {
      const vec2 q0 = pb[j], q1 = pb[(j + 1) % pb.size()];
      const vec2 eb = q1 - q0;
      const double lb = eb.norm();
      if (lb <= tol) continue;
      const vec2 nb(eb.y() / lb, -eb.x() / lb);
      if (na.dot(nb) > -1 + 1e-9) continue;
      if (std::abs(na.dot(q0 - p0)) > tol || std::abs(na.dot(q1 - p0)) > tol) continue;
      const vec2 t(na.y(), -na.x()); // e_x x t = n
      const double a0 = std::min(t.dot(p0), t.dot(p1)), a1 = std::max(t.dot(p0), t.dot(p1));
      const double b0 = std::min(t.dot(q0), t.dot(q1)), b1 = std::max(t.dot(q0), t.dot(q1));
      const double lo = std::max(a0, b0), hi = std::min(a1, b1);
      if (hi - lo <= min_area) continue;
      contact_patch<plane_strain> c;
      c.a = a;
      c.b = b;
      c.normal = na;
      c.tangent = t;
      const double mid = 0.5 * (lo + hi);
      c.centroid = p0 + t * (mid - t.dot(p0));
      c.outline = {vec2(lo - mid, 0.0), vec2(hi - mid, 0.0)};
      c.area = hi - lo; // per unit length along x
      c.tag = patch_tag(sa.edge_tag[i], sb.edge_tag[j]);
      out.push_back(std::move(c));
    }
  }
}

inline void add_patches(const block_shape<space_3d>& sa, const block_shape<space_3d>& sb, int a,
                        int b, double tol, double min_area,
                        std::vector<contact_patch<space_3d>>& out) {
  using geometry::vec2;
  using geometry::vec3;
  for (const auto& fa : sa.body.faces)
    for (const auto& fb : sb.body.faces) {
      if (fa.normal.dot(fb.normal) > -1 + 1e-9) continue;
      if (std::abs(fa.offset + fb.offset) > tol) continue;
      const vec3 n = fa.normal;
      const auto basis = geometry::plane_basis(n);
      const vec3 o = fa.loop[0];
      geometry::polygon pa = geometry::project(fa.loop, o, basis[0], basis[1]);
      geometry::polygon pb = geometry::project(fb.loop, o, basis[0], basis[1]);
      std::reverse(pb.begin(), pb.end()); // b's loop is counter-clockwise about -n
      geometry::polygon ov = geometry::simplify(geometry::intersect_convex(pa, pb), tol);
      if (ov.size() < 3) continue;
      const auto mo = geometry::moments(ov);
      if (mo.area <= min_area) continue;
      // Principal frame of the patch; a round (isotropic) patch keeps the plane basis.
      double angle = 0.0;
      const double trace = mo.i_xx + mo.i_yy;
      if (std::abs(mo.i_xx - mo.i_yy) + std::abs(mo.i_xy) > 1e-9 * trace)
        angle = 0.5 * std::atan2(2.0 * mo.i_xy, mo.i_yy - mo.i_xx); // major axis of int r r^T
      const vec3 t1 = std::cos(angle) * basis[0] + std::sin(angle) * basis[1];
      const vec3 t2 = n.cross(t1);
      contact_patch<space_3d> c;
      c.a = a;
      c.b = b;
      c.normal = n;
      c.tangent = t1;
      c.centroid = o + mo.centroid.x() * basis[0] + mo.centroid.y() * basis[1];
      for (const vec2& v : ov) {
        const vec3 p = o + v.x() * basis[0] + v.y() * basis[1] - c.centroid;
        c.outline.emplace_back(p.dot(t1), p.dot(t2));
      }
      c.area = mo.area;
      c.tag = patch_tag(fa.tag, fb.tag);
      out.push_back(std::move(c));
    }
}

} // namespace detail

/// All contact patches between the blocks, in a deterministic order (by block pair, then face).
template <class Space>
std::vector<contact_patch<Space>> detect_contacts(const std::vector<block_shape<Space>>& shapes,
                                                  const detection_options& opt = {}) {
  opt.validate();
  const double size = detail::median_extent(shapes);
  const double tol = opt.plane_tolerance * size;
  const double min_area = opt.min_area_fraction * (Space::dim == 3 ? size * size : size);
  const auto pairs = detail::candidate_pairs(shapes, size, tol);
  std::vector<contact_patch<Space>> out;
  out.reserve(pairs.size());
  for (const auto& [a, b] : pairs)
    detail::add_patches(shapes[static_cast<std::size_t>(a)], shapes[static_cast<std::size_t>(b)], a,
                        b, tol, min_area, out);
  return out;
}

} // namespace fdem
