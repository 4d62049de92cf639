// A contact patch: where a face (edge, in plane strain) of one block meets a coplanar, opposite
// face of another. Its frame, centroid, overlap polygon and the joint set it belongs to.
#pragma once

#include "fdem/blocks/space.hpp"
#include "fdem/geometry/polygon.hpp"

#include <Eigen/Core>

namespace fdem {

/// The overlap of two faces. The normal points from block `a` to block `b` (a < b). In 3D
/// `tangent` is the first in-plane axis (principal axis of the patch), the second is
/// normal x tangent, and `outline` is the overlap polygon in (t1, t2) coordinates about the
/// centroid. In plane strain `tangent` is (n_z, -n_y) (so that e_x x t = n) and `outline` holds
/// the segment's two ends as (s, 0).
template <class Space> struct contact_patch {
  using vec = Eigen::Matrix<double, Space::dim, 1>;
  int a = -1, b = -1;
  vec normal, tangent, centroid;
  geometry::polygon outline;
  double area = 0.0;
  int tag = -1; ///< joint set index of the faces, or -1
};

} // namespace fdem
