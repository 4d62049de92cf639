// Convex polyhedra as lists of planar faces: construction from three slabs (a joint-set cell),
// clipping by planes (a domain boundary) and exact mass properties (volume, centroid, inertia).
#pragma once

#include "fdem/geometry/polygon.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry> // cross()
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace fdem::geometry {

using vec3 = Eigen::Vector3d;
using mat3 = Eigen::Matrix3d;

/// A planar face: its vertex loop counter-clockwise seen from outside, its outward unit normal,
/// its plane offset (normal . x = offset) and a tag (the joint set that made it, or -1).
struct face {
  std::vector<vec3> loop;
  vec3 normal = vec3::Zero();
  double offset = 0.0;
  int tag = -1;
};

/// A convex polyhedron as the list of its faces.
struct polyhedron {
  std::vector<face> faces;
};

/// An orthonormal pair spanning the plane normal to `n`, chosen deterministically.
inline std::array<vec3, 2> plane_basis(const vec3& n) {
  const vec3 helper = std::abs(n.x()) < 0.9 ? vec3::UnitX() : vec3::UnitY();
  const vec3 t1 = n.cross(helper).normalized();
  return {t1, n.cross(t1)};
}

/// Projects a planar loop onto the plane frame (t1, t2) around `origin`.
inline polygon project(const std::vector<vec3>& loop, const vec3& origin, const vec3& t1,
                       const vec3& t2) {
  polygon p;
  p.reserve(loop.size());
  for (const vec3& v : loop)
    p.emplace_back((v - origin).dot(t1), (v - origin).dot(t2));
  return p;
}

/// The parallelepiped { lo_k <= n_k . x <= hi_k, k = 0..2 } with faces tagged by `tags`.
inline polyhedron parallelepiped(const std::array<vec3, 3>& n, const std::array<double, 3>& lo,
                                 const std::array<double, 3>& hi, const std::array<int, 3>& tags) {
  mat3 m;
  for (int k = 0; k < 3; ++k)
    m.row(k) = n[k].transpose();
  const mat3 inv = m.inverse();
  auto corner = [&](int a, int b, int c) {
    return vec3(inv * vec3(a ? hi[0] : lo[0], b ? hi[1] : lo[1], c ? hi[2] : lo[2]));
  };
  polyhedron ph;
  for (int k = 0; k < 3; ++k) {
    const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      face f;
      f.tag = tags[static_cast<std::size_t>(k)];
      f.normal = (side ? 1.0 : -1.0) * n[static_cast<std::size_t>(k)];
      f.offset = side ? hi[static_cast<std::size_t>(k)] : -lo[static_cast<std::size_t>(k)];
      const int idx[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      for (const auto& q : idx) {
        int s[3];
        s[k] = side;
        s[k1] = q[0];
        s[k2] = q[1];
        f.loop.push_back(corner(s[0], s[1], s[2]));
      }
      // Orient the loop counter-clockwise about the outward normal.
      const vec3 area2 = (f.loop[1] - f.loop[0]).cross(f.loop[2] - f.loop[0]);
      if (area2.dot(f.normal) < 0) std::reverse(f.loop.begin(), f.loop.end());
      f.normal.normalize();
      f.offset = f.normal.dot(f.loop[0]);
      ph.faces.push_back(std::move(f));
    }
  }
  return ph;
}

/// Keeps the part of `ph` where n . x <= d; the cut face gets tag `tag`. `tol` merges points.
inline polyhedron clip(const polyhedron& ph, const vec3& n, double d, int tag, double tol) {
  polyhedron out;
  std::vector<vec3> cut;
  for (const face& f : ph.faces) {
    face g;
    g.normal = f.normal;
    g.offset = f.offset;
    g.tag = f.tag;
    const std::size_t m = f.loop.size();
    for (std::size_t i = 0; i < m; ++i) {
      const vec3& a = f.loop[i];
      const vec3& b = f.loop[(i + 1) % m];
      const double da = n.dot(a) - d, db = n.dot(b) - d;
      if (da <= tol) g.loop.push_back(a);
      if (std::abs(da) <= tol) cut.push_back(a);
      if ((da < -tol && db > tol) || (da > tol && db < -tol)) {
        const vec3 x = a + (b - a) * (da / (da - db));
        g.loop.push_back(x);
        cut.push_back(x);
      }
    }
    if (g.loop.size() >= 3) out.faces.push_back(std::move(g));
  }
  // Cap: the cut points ordered by angle around their mean in the cutting plane.
  std::vector<vec3> unique;
  for (const vec3& p : cut)
    if (std::none_of(unique.begin(), unique.end(),
                     [&](const vec3& q) { return (p - q).norm() <= tol; }))
      unique.push_back(p);
  // A face already lying in the cutting plane is the cap: do not add it twice.
  const bool face_on_plane = std::any_of(out.faces.begin(), out.faces.end(), [&](const face& f) {
    return f.normal.dot(n.normalized()) > 1 - 1e-9 && std::abs(f.offset - d / n.norm()) <= tol;
  });
  if (unique.size() >= 3 && !face_on_plane) {
    vec3 mean = vec3::Zero();
    for (const vec3& p : unique)
      mean += p;
    mean /= static_cast<double>(unique.size());
    const vec3 nn = n.normalized();
    const auto basis = plane_basis(nn);
    std::sort(unique.begin(), unique.end(), [&](const vec3& a, const vec3& b) {
      return std::atan2((a - mean).dot(basis[1]), (a - mean).dot(basis[0])) <
             std::atan2((b - mean).dot(basis[1]), (b - mean).dot(basis[0]));
    });
    face cap;
    cap.loop = unique;
    cap.normal = nn;
    cap.offset = nn.dot(unique[0]);
    cap.tag = tag;
    out.faces.push_back(std::move(cap));
  }
  if (out.faces.size() < 4) out.faces.clear();
  return out;
}

/// Volume, centroid and the second-moment tensor about the centroid (int r r^T dV).
struct polyhedron_moments {
  double volume = 0.0;
  vec3 centroid = vec3::Zero();
  mat3 second_moment = mat3::Zero();
  /// Inertia tensor of a body of this shape and the given density.
  mat3 inertia(double density) const {
    return density * (second_moment.trace() * mat3::Identity() - second_moment);
  }
};

/// Exact mass properties by summing signed tetrahedra from an interior reference point.
inline polyhedron_moments moments(const polyhedron& ph) {
  polyhedron_moments m;
  vec3 ref = vec3::Zero();
  std::size_t count = 0;
  for (const face& f : ph.faces)
    for (const vec3& v : f.loop) {
      ref += v;
      ++count;
    }
  if (count == 0) return m;
  ref /= static_cast<double>(count);
  mat3 canonical;
  canonical << 2, 1, 1, 1, 2, 1, 1, 1, 2;
  canonical /= 120.0;
  double vol = 0.0;
  vec3 first = vec3::Zero();
  mat3 second = mat3::Zero();
  for (const face& f : ph.faces)
    for (std::size_t i = 1; i + 1 < f.loop.size(); ++i) {
      mat3 a;
      a.col(0) = f.loop[0] - ref;
      a.col(1) = f.loop[i] - ref;
      a.col(2) = f.loop[i + 1] - ref;
      const double det = a.determinant();
      vol += det / 6.0;
      first += det / 24.0 * (a.col(0) + a.col(1) + a.col(2));
      second += det * a * canonical * a.transpose();
    }
  if (vol <= 0.0) return m;
  const vec3 g = first / vol;
  m.volume = vol;
  m.centroid = ref + g;
  m.second_moment = second - vol * g * g.transpose();
  return m;
}

} // namespace fdem::geometry
