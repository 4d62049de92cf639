// The geometry of one block in each space: a convex polygon in y-z with tagged edges, or a convex
// polyhedron with tagged faces. A tag is the joint set that made the edge/face, or -1 for a
// domain boundary (a free or clipped surface).
#pragma once

#include "fdem/blocks/space.hpp"
#include "fdem/geometry/polygon.hpp"
#include "fdem/geometry/polyhedron.hpp"

#include <vector>

namespace fdem {

template <class Space> struct block_shape;

/// A plane-strain block: a convex counter-clockwise polygon in (y, z); edge i runs from vertex i
/// to vertex i + 1 and carries tag edge_tag[i]. Per unit length along x.
template <> struct block_shape<plane_strain> {
  geometry::polygon outline;
  std::vector<int> edge_tag;
};

/// A 3D block: a convex polyhedron whose faces carry their tags.
template <> struct block_shape<space_3d> { geometry::polyhedron body; };

/// Axis-aligned bounds of a shape in model coordinates ((y, z) in plane strain).
template <class Space> struct bounds { Eigen::Matrix<double, Space::dim, 1> lo, hi; };

inline bounds<plane_strain> shape_bounds(const block_shape<plane_strain>& s) {
  bounds<plane_strain> b;
  b.lo.setConstant(1e300);
  b.hi.setConstant(-1e300);
  for (const auto& v : s.outline) {
    b.lo = b.lo.cwiseMin(v);
    b.hi = b.hi.cwiseMax(v);
  }
  return b;
}

inline bounds<space_3d> shape_bounds(const block_shape<space_3d>& s) {
  bounds<space_3d> b;
  b.lo.setConstant(1e300);
  b.hi.setConstant(-1e300);
  for (const auto& f : s.body.faces)
    for (const auto& v : f.loop) {
      b.lo = b.lo.cwiseMin(v);
      b.hi = b.hi.cwiseMax(v);
    }
  return b;
}

/// Mass properties of a block of unit density: measure (area per metre or volume), centroid,
/// and the inertia tensor components in the space's storage order.
template <class Space> struct shape_properties {
  double measure = 0.0;
  Eigen::Matrix<double, Space::dim, 1> centroid;
  double inertia[Space::inertia] = {};
};

inline shape_properties<plane_strain> properties(const block_shape<plane_strain>& s) {
  const auto m = geometry::moments(s.outline);
  shape_properties<plane_strain> p;
  p.measure = m.area;
  p.centroid = m.centroid;
  p.inertia[0] = m.i_xx + m.i_yy; // polar moment about x: int (y^2 + z^2) dA
  return p;
}

inline shape_properties<space_3d> properties(const block_shape<space_3d>& s) {
  const auto m = geometry::moments(s.body);
  shape_properties<space_3d> p;
  p.measure = m.volume;
  p.centroid = m.centroid;
  const auto inertia = m.inertia(1.0);
  p.inertia[0] = inertia(0, 0);
  p.inertia[1] = inertia(1, 1);
  p.inertia[2] = inertia(2, 2);
  p.inertia[3] = inertia(0, 1);
  p.inertia[4] = inertia(0, 2);
  p.inertia[5] = inertia(1, 2);
  return p;
}

} // namespace fdem
