// The region a rock mass fills: a polygon in the y-z plane extruded over [0, X_L] along x.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/geometry/polygon.hpp"

#include <cmath>
#include <sstream>

namespace fdem {

/// A prismatic domain: `section` (counter-clockwise, in (y, z)) extruded over [0, length_x].
struct prism_domain {
  geometry::polygon section;
  double length_x = 1.0;

  /// Throws invalid_parameter for an empty or degenerate section or a bad length.
  void validate() const {
    detail::require(section.size() >= 3, "prism_domain.section vertex count", section.size(),
                    "needs at least 3 vertices");
    for (const auto& v : section) {
      detail::require_finite("prism_domain.section vertex y", v.x());
      detail::require_finite("prism_domain.section vertex z", v.y());
    }
    const double a = geometry::signed_area(section);
    detail::require(a > 0, "prism_domain.section signed area [m^2]", a,
                    "must be > 0 (an empty domain, or vertices not counter-clockwise)");
    detail::require_positive("prism_domain.length_x [m]", length_x);
  }
  double area() const { return geometry::signed_area(section); }
};

/// A rectangle [y0, y1] x [z0, z1] as a counter-clockwise section.
inline geometry::polygon rectangle(double y0, double z0, double y1, double z1) {
  return {{y0, z0}, {y1, z0}, {y1, z1}, {y0, z1}};
}

} // namespace fdem
