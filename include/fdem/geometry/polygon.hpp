// Polygons in a plane: area, centroid, second moments, clipping (convex ones), point containment
// and the simplicity check. Used for 2D blocks, for the faces of 3D blocks projected into their
// plane, for contact patches and for the sections and regions a scene draws.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

namespace fdem::geometry {

using vec2 = Eigen::Vector2d;
using polygon = std::vector<vec2>; ///< vertices in counter-clockwise order

/// Signed area (positive for counter-clockwise order).
inline double signed_area(const polygon& p) {
  double a = 0.0;
  for (std::size_t i = 0, n = p.size(); i < n; ++i) {
    const vec2& u = p[i];
    const vec2& v = p[(i + 1) % n];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}

/// Area, centroid and second moments about the centroid (Ixx = int y'^2, Iyy = int x'^2,
/// Ixy = int x'y'), exact for any simple polygon.
struct polygon_moments {
  double area = 0.0;
  vec2 centroid = vec2::Zero();
  double i_xx = 0.0, i_yy = 0.0, i_xy = 0.0;
};

inline polygon_moments moments(const polygon& p) {
  polygon_moments m;
  const std::size_t n = p.size();
  if (n < 3) return m;
  // Shift to the first vertex to keep the sums well conditioned far from the origin.
  const vec2 o = p[0];
  double a = 0, cx = 0, cy = 0, sxx = 0, syy = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const vec2 u = p[i] - o, v = p[(i + 1) % n] - o;
    const double cr = u.x() * v.y() - v.x() * u.y();
    a += cr;
    cx += (u.x() + v.x()) * cr;
    cy += (u.y() + v.y()) * cr;
    sxx += (u.y() * u.y() + u.y() * v.y() + v.y() * v.y()) * cr;
    syy += (u.x() * u.x() + u.x() * v.x() + v.x() * v.x()) * cr;
    sxy += (u.x() * v.y() + 2 * u.x() * u.y() + 2 * v.x() * v.y() + v.x() * u.y()) * cr;
  }
  a *= 0.5;
  if (a == 0.0) return m;
  const double gx = cx / (6 * a), gy = cy / (6 * a);
  m.area = std::abs(a);
  m.centroid = o + vec2(gx, gy);
  const double s = a < 0 ? -1.0 : 1.0;
  m.i_xx = s * sxx / 12.0 - m.area * gy * gy;
  m.i_yy = s * syy / 12.0 - m.area * gx * gx;
  m.i_xy = s * sxy / 24.0 - m.area * gx * gy;
  return m;
}

/// Keeps the part of `p` where n.x <= d (Sutherland-Hodgman against one half-plane).
inline polygon clip(const polygon& p, const vec2& n, double d) {
  polygon out;
  const std::size_t m = p.size();
  out.reserve(m + 1);
  for (std::size_t i = 0; i < m; ++i) {
    const vec2& a = p[i];
    const vec2& b = p[(i + 1) % m];
    const double da = n.dot(a) - d, db = n.dot(b) - d;
    if (da <= 0) out.push_back(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  return out;
}

/// Intersection of two convex counter-clockwise polygons.
inline polygon intersect_convex(const polygon& subject, const polygon& clipper) {
  polygon out = subject;
  const std::size_t m = clipper.size();
  for (std::size_t i = 0; i < m && out.size() >= 3; ++i) {
    const vec2& a = clipper[i];
    const vec2 e = clipper[(i + 1) % m] - a;
    const vec2 outward(e.y(), -e.x()); // right of a CCW edge is outside
    out = clip(out, outward, outward.dot(a));
  }
  if (out.size() < 3) out.clear();
  return out;
}

/// Removes consecutive vertices closer than `tol` and collinear ones, so that a clipped
/// parallelogram stays a 4-gon.
inline polygon simplify(const polygon& p, double tol) {
  polygon q;
  for (const vec2& v : p)
    if (q.empty() || (v - q.back()).norm() > tol) q.push_back(v);
  while (q.size() > 1 && (q.front() - q.back()).norm() <= tol)
    q.pop_back();
  bool changed = true;
  while (changed && q.size() > 3) {
    changed = false;
    for (std::size_t i = 0; i < q.size(); ++i) {
      const vec2& a = q[(i + q.size() - 1) % q.size()];
      const vec2& b = q[i];
      const vec2& c = q[(i + 1) % q.size()];
      const vec2 ac = c - a;
      const double len = ac.norm();
      const double dist = len > 0 ? std::abs(ac.x() * (b - a).y() - ac.y() * (b - a).x()) / len : 0;
      if (dist <= tol) {
        q.erase(q.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        break;
      }
    }
  }
  return q;
}

/// True when `x` lies inside or on the boundary of the simple polygon `p` (any orientation).
inline bool contains(const polygon& p, const vec2& x, double tol = 1e-12) {
  bool inside = false;
  const std::size_t n = p.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const vec2& a = p[i];
    const vec2& b = p[j];
    const vec2 ab = b - a;
    const double len = ab.norm();
    if (len > 0) {
      const double t = (x - a).dot(ab) / (len * len);
      if (t >= 0 && t <= 1 && (a + t * ab - x).norm() <= tol) return true;
    }
    if ((a.y() > x.y()) != (b.y() > x.y()) &&
        x.x() < (b.x() - a.x()) * (x.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

/// How two closed segments [a, b] and [c, d] meet.
enum class segment_contact { none, crossing, touching };

/// crossing: each segment's ends lie strictly on both sides of the other's line; touching: an end
/// of one lies on the other (collinear overlaps included); none otherwise. Exact in the sign of
/// each cross product.
inline segment_contact segments_meet(const vec2& a, const vec2& b, const vec2& c, const vec2& d) {
  auto cross = [](const vec2& u, const vec2& v) { return u.x() * v.y() - u.y() * v.x(); };
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return segment_contact::crossing;
  auto on = [](const vec2& p, const vec2& q, const vec2& r, double cr) {
    return cr == 0 && std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4)
             ? segment_contact::touching
             : segment_contact::none;
}

/// What keeps a polygon from being simple. Edge i runs from vertex i to vertex i + 1 (0-based).
struct simplicity_defect {
  enum kind_type { repeated_vertex, crossing, touching };
  kind_type kind;
  std::size_t i; ///< repeated_vertex: the zero-length edge; else the first of the two edges
  std::size_t j; ///< the second edge (i < j, not adjacent); repeated_vertex: i
};

/// The first defect: the first zero-length edge (a repeated vertex, which would otherwise show
/// as its neighbours touching), else the first pair of edges i < j, not adjacent, that meet, in
/// order of i then j. Nothing when `p` is simple. O(n^2).
inline std::optional<simplicity_defect> first_simplicity_defect(const polygon& p) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i)
    if (!((p[(i + 1) % n] - p[i]).norm() > 0))
      return simplicity_defect{simplicity_defect::repeated_vertex, i, i};
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue; // adjacent through the closing edge
      const auto meet = segments_meet(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]);
      if (meet != segment_contact::none)
        return simplicity_defect{meet == segment_contact::crossing ? simplicity_defect::crossing
                                                                   : simplicity_defect::touching,
                                 i, j};
    }
  }
  return std::nullopt;
}

/// True when the polygon is convex and counter-clockwise: no turn to the right by more than an
/// angle of 1e-12 rad. For polygons given exactly (a scene's section); a computed outline, whose
/// vertices carry round-off, needs the overload with a distance tolerance below.
inline bool is_convex_ccw(const polygon& p) {
  const std::size_t n = p.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const vec2 e1 = p[(i + 1) % n] - p[i];
    const vec2 e2 = p[(i + 2) % n] - p[(i + 1) % n];
    if (e1.x() * e2.y() - e1.y() * e2.x() < -1e-12 * e1.norm() * e2.norm()) return false;
  }
  return signed_area(p) > 0;
}

/// True when the polygon is counter-clockwise and convex within the distance `tol`: no vertex
/// lies more than `tol` inside the chord between its two neighbours. A vertex computed on an edge
/// (a clipped point, a trace's break point) is off the edge's line by its rounding, an absolute
/// distance, which next to a short piece of the edge can be a turn above the angle test's 1e-12.
inline bool is_convex_ccw(const polygon& p, double tol) {
  const std::size_t n = p.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const vec2& a = p[i];
    const vec2& b = p[(i + 1) % n];
    const vec2& c = p[(i + 2) % n];
    const vec2 e1 = b - a, e2 = c - b;
    // e1 x e2 = (b - a) x (c - a): the chord's length times b's distance to the right of a -> c
    // (outward); a dent lies to its left.
    if (e1.x() * e2.y() - e1.y() * e2.x() < -tol * (c - a).norm()) return false;
  }
  return signed_area(p) > 0;
}

} // namespace fdem::geometry
