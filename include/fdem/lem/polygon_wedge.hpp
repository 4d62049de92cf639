// Limit equilibrium of the rock above one sliding plane in an arbitrary cross-section polygon,
// computed by clipping rather than by a closed form: the LEM that sees the same slope as the DEM
// ("ds_lem_geometry") and the independent check of Eqs. 8 and 13.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/geometry/polygon.hpp"
#include "fdem/lem/plane_failure.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace fdem::lem {

/// A sliding plane in the y-z cross-section (points are (y, z)): through `point`, dipping at
/// `theta` toward -y, i.e. rising into the slope as z - point.z = (y - point.y) tan theta.
struct sliding_plane {
  Eigen::Vector2d point;
  double theta;
};

/// The rock free to slide on a plane, per unit length along strike.
struct polygon_wedge {
  geometry::polygon region; ///< the wedge's cross-section
  double area;              ///< m^2; its weight is unit_weight * area (N/m)
  double sliding_length;    ///< length of the plane under the wedge, inside the rock (m)
  Eigen::Vector2d exit;     ///< where the plane daylights (far end of the sliding surface)
  sliding_plane plane;      ///< the plane it slides on
};

namespace detail {

inline void require_section(const geometry::polygon& section) {
  fdem::detail::require(section.size() >= 3, "section.size()", section.size(),
                        "a cross-section needs at least 3 vertices");
  for (const Eigen::Vector2d& v : section)
    fdem::detail::require(v.allFinite(), "section vertex", v.transpose(), "must be finite");
  fdem::detail::require(geometry::signed_area(section) != 0.0, "section area",
                        geometry::signed_area(section), "must be non-zero");
}

inline double section_size(const geometry::polygon& section) {
  double size = 0.0;
  for (const Eigen::Vector2d& v : section)
    size = std::max(size, (v - section.front()).cwiseAbs().maxCoeff());
  return size;
}

} // namespace detail

/// The rock of `section` (a simple polygon, either orientation) above `plane` and ahead of its
/// point. Sutherland-Hodgman against two half-planes: above the plane's line, and on the uphill
/// side of the normal through `plane.point` (the sliding surface is the half-line from the cut's
/// foot into the slope; without this the base below the cut floor, which lies above the plane's
/// downward extension, would join the wedge). Assumes that this rock is one piece resting on
/// one segment of the plane (true for a slope whose free surface is a single-valued z(y) behind
/// a vertical cut); a section whose plane crosses air under the wedge throws invalid_parameter.
inline polygon_wedge wedge_above_plane(const geometry::polygon& section,
                                       const sliding_plane& plane) {
  detail::require_section(section);
  fdem::detail::require(plane.point.allFinite(), "plane.point", plane.point.transpose(),
                        "must be finite");
  detail::require_acute("plane.theta", plane.theta);

  const Eigen::Vector2d along(std::cos(plane.theta), std::sin(plane.theta));
  const Eigen::Vector2d up(-along.y(), along.x());
  const Eigen::Vector2d& p0 = plane.point;
  // geometry::clip keeps n.x <= d.
  geometry::polygon region = geometry::clip(section, -up, -up.dot(p0));
  region = geometry::clip(region, -along, -along.dot(p0));

  const double tol = 1e-12 * std::max(detail::section_size(section), p0.cwiseAbs().maxCoeff());
  region = geometry::simplify(region, tol);
  polygon_wedge w{region, 0.0, 0.0, p0, plane};
  if (region.size() < 3) {
    w.region.clear();
    return w;
  }
  w.area = std::abs(geometry::signed_area(region));

  double far = 0.0;
  for (std::size_t i = 0, n = region.size(); i < n; ++i) {
    const Eigen::Vector2d& a = region[i];
    const Eigen::Vector2d& b = region[(i + 1) % n];
    if (std::abs(up.dot(a - p0)) > tol || std::abs(up.dot(b - p0)) > tol) continue;
    const Eigen::Vector2d mid = 0.5 * (a + b);
    fdem::detail::require(geometry::contains(section, mid, tol), "section", mid.transpose(),
                          "has air under the rock above the plane at this point: the profile is "
                          "outside the single-wedge assumption");
    w.sliding_length += (b - a).norm();
    for (const Eigen::Vector2d* v : {&a, &b})
      if (along.dot(*v - p0) > far) {
        far = along.dot(*v - p0);
        w.exit = *v;
      }
  }
  return w;
}

/// F = (c L + W cos theta tan phi) / (W sin theta) for a wedge from wedge_above_plane.
inline double factor_of_safety(const polygon_wedge& wedge, const joint_strength& strength,
                               double unit_weight) {
  const double theta = wedge.plane.theta;
  detail::require_acute("wedge.plane.theta", theta);
  detail::require_strength(strength);
  fdem::detail::require_positive("unit_weight", unit_weight);
  fdem::detail::require(std::isfinite(wedge.area) && wedge.area > 0.0, "wedge.area", wedge.area,
                        "must be > 0: there is no rock above the sliding plane");
  fdem::detail::require_non_negative("wedge.sliding_length", wedge.sliding_length);
  const double weight = unit_weight * wedge.area;
  return (strength.cohesion * wedge.sliding_length +
          weight * std::cos(theta) * std::tan(strength.friction_angle)) /
         (weight * std::sin(theta));
}

/// Factor of safety of the rock above `plane` in `section`.
inline double factor_of_safety_polygon(const geometry::polygon& section, const sliding_plane& plane,
                                       const joint_strength& strength, double unit_weight) {
  return factor_of_safety(wedge_above_plane(section, plane), strength, unit_weight);
}

/// The Fig. 2 / Fig. 10 cross-section after a cut of depth D (0 <= D <= Z_L): a base of
/// thickness `base_thickness` under the toe level, the toe at (0, base_thickness), the cut at
/// y_t = D / tan alpha (counter-clockwise). Fig. 2 is base_thickness = 10 m, Fig. 10 is 0.
inline geometry::polygon excavated_section(const plateau_slope& slope, double base_thickness,
                                           double depth) {
  detail::require_slope(slope);
  fdem::detail::require_non_negative("base_thickness", base_thickness);
  fdem::detail::require(std::isfinite(depth) && depth >= 0.0 &&
                            detail::depth_within_slope(slope, depth),
                        "depth", depth, "must be in [0, slope.height]");
  const double crest_y = slope.width - slope.plateau;
  const double zb = base_thickness, cut_y = std::min(depth / std::tan(slope.alpha), crest_y);
  const double top = zb + slope.height;
  depth = std::min(depth, slope.height);
  geometry::polygon candidate;
  if (zb > 0)
    candidate.emplace_back(0.0, 0.0);
  else
    candidate.emplace_back(cut_y, 0.0);
  candidate.emplace_back(slope.width, 0.0);
  candidate.emplace_back(slope.width, top);
  candidate.emplace_back(crest_y, top);
  candidate.emplace_back(cut_y, zb + depth);
  if (zb > 0) {
    candidate.emplace_back(cut_y, zb);
    candidate.emplace_back(0.0, zb);
  }
  geometry::polygon section;
  for (const Eigen::Vector2d& v : candidate)
    if (section.empty() || v != section.back()) section.push_back(v);
  while (section.size() > 1 && section.front() == section.back())
    section.pop_back();
  return section;
}

/// Depth (m) where the clipped wedge of excavated_section has F = 1 on the plane through the cut's
/// foot at `theta`, by bisection to `tolerance` (m); `mode` is read off the wedge (exit on the
/// face or on the plateau). Depths are limited to the slope height and to planes that do not
/// run into the fixed back boundary below the plateau. Independent of Eqs. 8-13 by construction.
inline plateau_critical_depth critical_depth_polygon(const plateau_slope& slope,
                                                     double base_thickness, double theta,
                                                     const joint_strength& strength,
                                                     double unit_weight, double tolerance = 1e-6) {
  detail::require_slope(slope);
  fdem::detail::require_non_negative("base_thickness", base_thickness);
  detail::require_acute("theta", theta);
  detail::require_strength(strength);
  fdem::detail::require_positive("unit_weight", unit_weight);
  fdem::detail::require_positive("tolerance", tolerance);
  const double phi = strength.friction_angle;
  if (theta <= phi)
    return {false, 0.0, wedge_case::none, 0, detail::never_slides_reason(theta, phi)};

  const double top = base_thickness + slope.height;
  const double tol = 1e-9 * std::max(slope.width, top);
  const auto wedge_at = [&](double depth) {
    const sliding_plane plane{{depth / std::tan(slope.alpha), base_thickness}, theta};
    return wedge_above_plane(excavated_section(slope, base_thickness, depth), plane);
  };
  const auto mode_of = [&](const polygon_wedge& w) {
    if (w.area <= 0.0) return wedge_case::none;
    if (w.exit[0] >= slope.width - tol && w.exit[1] < top - tol) return wedge_case::none;
    return w.exit[1] < top - tol ? wedge_case::triangle : wedge_case::quadrilateral;
  };

  // The exit moves back as D grows, so the admissible depths are an interval (0, max_depth].
  int iterations = 0;
  double max_depth = slope.height;
  if (mode_of(wedge_at(max_depth)) == wedge_case::none) {
    double lo = 0.0, hi = max_depth;
    while (hi - lo > tolerance && iterations < 200) {
      const double mid = 0.5 * (lo + hi);
      ++iterations;
      (mode_of(wedge_at(mid)) == wedge_case::none ? hi : lo) = mid;
    }
    if (lo == 0.0)
      return {
          false, 0.0, wedge_case::none, iterations,
          "the plane reaches the back boundary below the crest level for every depth (theta = " +
              detail::deg_text(theta) + "): no free wedge, no critical depth"};
    max_depth = lo;
  }
  const auto fos = [&](double depth) {
    return factor_of_safety(wedge_at(depth), strength, unit_weight);
  };
  const double fos_at_max = fos(max_depth);
  if (fos_at_max > 1.0) {
    std::ostringstream os;
    os << "F = " << fos_at_max << " > 1 at the deepest admissible cut D = " << max_depth << " m ("
       << (max_depth == slope.height ? "the cut reaches the crest"
                                     : "deeper cuts move the exit beyond the back boundary")
       << "): stable on this plane at every depth, no critical depth";
    return {false, 0.0, wedge_case::none, iterations, os.str()};
  }
  int root_iterations = 0;
  const double depth =
      strength.cohesion == 0.0
          ? 0.0
          : detail::bisect_unit_crossing(fos, max_depth, tolerance, root_iterations);
  const wedge_case mode = mode_of(wedge_at(std::max(depth, tolerance)));
  return {true, depth, mode, iterations + root_iterations,
          strength.cohesion == 0.0 ? "c = 0 and theta > phi: the wedge slides at any depth of cut"
                                   : ""};
}

} // namespace fdem::lem
