// Limit equilibrium of the rock above one sliding plane in an arbitrary cross-section polygon,
// computed by clipping rather than by a closed form: the LEM that sees the same slope as the DEM
// ("ds_lem_geometry"), the independent check of Eqs. 8 and 13, and the same block under a tension
// crack, water, seismic coefficients, surcharge and an anchor.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/geometry/polygon.hpp"
#include "fdem/lem/limit_equilibrium.hpp"
#include "fdem/lem/loads.hpp"
#include "fdem/lem/plane_failure.hpp"
#include "fdem/lem/section_water.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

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

/// Sliding length and exit of a wedge whose region is set: the edges on the plane's line; refuses
/// a base that crosses air (a point of it outside `section`).
inline void measure_base(polygon_wedge& w, const geometry::polygon& section, double tol) {
  const Eigen::Vector2d along(std::cos(w.plane.theta), std::sin(w.plane.theta));
  const Eigen::Vector2d up(-along.y(), along.x());
  const Eigen::Vector2d& p0 = w.plane.point;
  const geometry::polygon& region = w.region;
  double far = 0.0;
  w.sliding_length = 0.0;
  w.exit = p0;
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
  detail::measure_base(w, section, tol);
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

/// Every load on a section's block besides its weight.
struct section_loads {
  std::optional<double> crack_y; ///< a vertical tension crack at this y (m): the block ends there
  section_water water;
  seismic_coefficients seismic;
  surcharge_loads surcharge; ///< acts on the block's upward-facing ground surface, in plan
  section_anchor anchor;
};

/// F of a loaded block of a section and the forces it comes from (N/m along strike).
struct section_result {
  polygon_wedge wedge;   ///< the block: above the plane, ahead of the crack if there is one
  sliding_check sliding; ///< F, its status and N', S, the resistance
  double weight = 0.0;
  double crack_depth = 0.0; ///< the crack face's height (m); 0 without a crack
  Eigen::Vector2d base_water_force = Eigen::Vector2d::Zero();    ///< on the sliding surface
  Eigen::Vector2d crack_water_force = Eigen::Vector2d::Zero();   ///< in the crack
  Eigen::Vector2d surface_water_force = Eigen::Vector2d::Zero(); ///< free water on the ground
  double surcharge_force = 0.0;
  Eigen::Vector2d active_force = Eigen::Vector2d::Zero(); ///< all loads but reaction and passive
};

namespace detail {

enum class edge_kind { base, crack, ground };

inline edge_kind classify_edge(const polygon_wedge& w, const std::optional<double>& crack_y,
                               const Eigen::Vector2d& a, const Eigen::Vector2d& b, double tol) {
  const Eigen::Vector2d up(-std::sin(w.plane.theta), std::cos(w.plane.theta));
  if (std::abs(up.dot(a - w.plane.point)) <= tol && std::abs(up.dot(b - w.plane.point)) <= tol)
    return edge_kind::base;
  if (crack_y && std::abs(a.x() - *crack_y) <= tol && std::abs(b.x() - *crack_y) <= tol)
    return edge_kind::crack;
  return edge_kind::ground;
}

} // namespace detail

/// F of the rock above `plane` in `section` (as wedge_above_plane), cut at `loads.crack_y` by a
/// vertical tension crack, under its weight with kh and kv, water (a phreatic surface on every
/// face below it, or the textbook's crack-and-plane distribution), surcharge on its ground
/// surface and an anchor; resolved as in lem/limit_equilibrium.hpp. Throws invalid_parameter for
/// a bad section, plane or load, a crack that does not cut the block, or a water surface that
/// does not span it.
inline section_result analyse_polygon_wedge(const geometry::polygon& section,
                                            const sliding_plane& plane,
                                            const joint_strength& strength, double unit_weight,
                                            const section_loads& loads) {
  detail::require_strength(strength);
  fdem::detail::require_positive("unit_weight", unit_weight);
  detail::require_section_water(loads.water);
  detail::require_seismic(loads.seismic);
  detail::require_surcharge(loads.surcharge);
  detail::require_anchor(loads.anchor);
  section_result r;
  r.wedge = wedge_above_plane(section, plane);
  polygon_wedge& w = r.wedge;
  fdem::detail::require(w.area > 0.0, "wedge.area", w.area,
                        "must be > 0: there is no rock above the sliding plane");
  const double tol =
      1e-12 * std::max(detail::section_size(section), plane.point.cwiseAbs().maxCoeff());
  if (loads.crack_y) {
    const double yc = *loads.crack_y;
    if (!(std::isfinite(yc) && yc > plane.point.x() + tol && yc < w.exit.x() - tol)) {
      std::ostringstream os;
      os << "must cut the block: a y strictly between the plane's foot " << plane.point.x()
         << " m and its exit " << w.exit.x() << " m";
      const std::string allowed = os.str();
      fdem::detail::require(false, "crack_y", yc, allowed.c_str());
    }
    w.region = geometry::simplify(geometry::clip(w.region, {1.0, 0.0}, yc), tol);
    w.area = std::abs(geometry::signed_area(w.region));
    detail::measure_base(w, section, tol);
  }
  fdem::detail::require(w.sliding_length > 0.0 && w.area > 0.0, "wedge.sliding_length",
                        w.sliding_length,
                        "must be > 0 with rock above it: the plane passes under no rock of the "
                        "block (it runs through air, e.g. steeper than the face at its foot)");
  if (geometry::signed_area(w.region) < 0.0) std::reverse(w.region.begin(), w.region.end());
  r.weight = unit_weight * w.area;

  const Eigen::Vector2d along(std::cos(plane.theta), std::sin(plane.theta));
  double s_min = std::numeric_limits<double>::infinity(), s_max = -s_min;
  for (std::size_t i = 0, n = w.region.size(); i < n; ++i) {
    const Eigen::Vector2d& a = w.region[i];
    const Eigen::Vector2d& b = w.region[(i + 1) % n];
    const detail::edge_kind kind = detail::classify_edge(w, loads.crack_y, a, b, tol);
    if (kind == detail::edge_kind::crack) r.crack_depth += (b - a).norm();
    if (kind == detail::edge_kind::base)
      for (const Eigen::Vector2d* v : {&a, &b}) {
        s_min = std::min(s_min, along.dot(*v - plane.point));
        s_max = std::max(s_max, along.dot(*v - plane.point));
      }
    if (kind == detail::edge_kind::ground && b.x() < a.x()) // faces up: rock below, a ccw edge
      r.surcharge_force += surcharge_on(loads.surcharge, b.x(), a.x());
  }

  const section_water& water = loads.water;
  const textbook_plane_water textbook =
      water.kind == section_water_kind::hoek_bray
          ? make_textbook_plane_water(plane.point + s_min * along, plane.point + s_max * along,
                                      water.fill, r.crack_depth)
          : textbook_plane_water{};
  for (std::size_t i = 0, n = w.region.size(); water.kind != section_water_kind::dry && i < n;
       ++i) {
    const Eigen::Vector2d& a = w.region[i];
    const Eigen::Vector2d& b = w.region[(i + 1) % n];
    const detail::edge_kind kind = detail::classify_edge(w, loads.crack_y, a, b, tol);
    double integral = 0.0;
    if (water.kind == section_water_kind::phreatic) {
      integral = detail::positive_head_integral(
          a, b, detail::phreatic_breaks(water.surface, a, b), [&](const Eigen::Vector2d& x) {
            return detail::phreatic_level(water.surface, x.x()) - x.y();
          });
    } else if (kind == detail::edge_kind::base) {
      std::vector<double> breaks{0.0, 1.0};
      const double sa = along.dot(a - plane.point), sb = along.dot(b - plane.point);
      const double mid = 0.5 * (s_min + s_max);
      if (!loads.crack_y && (mid - sa) * (mid - sb) < 0.0)
        breaks.insert(breaks.begin() + 1, (mid - sa) / (sb - sa));
      integral = detail::positive_head_integral(
          a, b, breaks, [&](const Eigen::Vector2d& x) { return textbook.plane_head(x); });
    } else if (kind == detail::edge_kind::crack) {
      integral = detail::positive_head_integral(
          a, b, {0.0, 1.0}, [&](const Eigen::Vector2d& x) { return textbook.crack_head(x); });
    }
    const Eigen::Vector2d force = detail::edge_water_force(a, b, water.unit_weight, integral);
    (kind == detail::edge_kind::base    ? r.base_water_force
     : kind == detail::edge_kind::crack ? r.crack_water_force
                                        : r.surface_water_force) += force;
  }

  const Eigen::Vector2d anchor = loads.anchor.force * detail::anchor_direction(loads.anchor);
  const bool active = loads.anchor.mode == anchor_mode::active;
  r.active_force = detail::body_force(r.weight, loads.seismic) +
                   Eigen::Vector2d(0.0, -r.surcharge_force) + r.base_water_force +
                   r.crack_water_force + r.surface_water_force +
                   (active ? anchor : Eigen::Vector2d::Zero());
  r.sliding = check_sliding(r.active_force, active ? Eigen::Vector2d::Zero() : anchor, plane.theta,
                            w.sliding_length, strength);
  return r;
}

/// The textbook water's fill (loads.water.kind must be hoek_bray) at which F falls to `target`.
inline lem_root polygon_fill_for_fos(const geometry::polygon& section, const sliding_plane& plane,
                                     const joint_strength& strength, double unit_weight,
                                     section_loads loads, double target = 1.0,
                                     double tolerance = 1e-10) {
  fdem::detail::require(loads.water.kind == section_water_kind::hoek_bray, "water.kind",
                        static_cast<int>(loads.water.kind),
                        "must be hoek_bray: a fill is the textbook distribution's; for a phreatic "
                        "surface, bisect on its level with solve_for_fos");
  return detail::fill_for_fos(
      [&](double fill) {
        loads.water.fill = fill;
        return analyse_polygon_wedge(section, plane, strength, unit_weight, loads)
            .sliding.factor_of_safety;
      },
      target, tolerance);
}

/// The kh (kv as given) at which the section's block reaches F = `target`: its yield acceleration.
inline lem_root polygon_yield_kh(const geometry::polygon& section, const sliding_plane& plane,
                                 const joint_strength& strength, double unit_weight,
                                 section_loads loads, double target = 1.0,
                                 double tolerance = 1e-10) {
  return detail::yield_kh(
      [&](double kh) {
        loads.seismic.kh = kh;
        return analyse_polygon_wedge(section, plane, strength, unit_weight, loads)
            .sliding.factor_of_safety;
      },
      target, tolerance);
}

/// The anchor force (N/m, at the loads' anchor plunge and mode) that brings F to `target`.
inline lem_root polygon_anchor_force_for_fos(const geometry::polygon& section,
                                             const sliding_plane& plane,
                                             const joint_strength& strength, double unit_weight,
                                             section_loads loads, double target,
                                             double relative_tolerance = 1e-12) {
  loads.anchor.force = 0.0;
  const double weight = analyse_polygon_wedge(section, plane, strength, unit_weight, loads).weight;
  return detail::force_for_fos(
      [&](double force) {
        loads.anchor.force = force;
        return analyse_polygon_wedge(section, plane, strength, unit_weight, loads)
            .sliding.factor_of_safety;
      },
      weight, target, relative_tolerance, "anchor.force");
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
