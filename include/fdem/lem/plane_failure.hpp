// Limit equilibrium of a rigid wedge sliding on one joint plane through the foot of a vertical
// excavation (paper Sects. 3.3 and 4.5, Eqs. 6-13): closed forms for the triangular wedge and the
// quadrilateral wedge of a slope with a plateau, and the critical excavation depth where F = 1.
#pragma once

#include "fdem/detail/require.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace fdem::lem {

/// Mohr-Coulomb strength of the sliding joint: cohesion c (Pa) and friction angle phi (rad).
struct joint_strength {
  double cohesion;
  double friction_angle;
};

/// Outcome of a critical-depth search: `depth` (m) is meaningful only when `exists`; `reason`
/// says in words why there is no root (or notes a degenerate root such as c = 0).
struct critical_depth {
  bool exists;
  double depth;
  std::string reason;
};

/// Which wedge a plane cuts off (Sect. 4.5): it exits on the natural slope face (case 1), on the
/// plateau (case 2), or beyond the fixed back boundary, which leaves nothing free to slide.
enum class wedge_case { none = 0, triangle = 1, quadrilateral = 2 };

/// Fig. 10's slope, toe at (y, z) = (0, 0): face at alpha up to the crest (Y_L - d, Z_L), then a
/// plateau of width d to the back boundary y = Y_L. Redundant on purpose (Z_L = (Y_L - d) tan
/// alpha, checked) so that every symbol of Eq. 13 is at hand; make_plateau_slope fills it in.
struct plateau_slope {
  double alpha;   ///< natural slope angle (rad)
  double height;  ///< Z_L, crest height above the toe (m)
  double width;   ///< Y_L, toe to back boundary (m)
  double plateau; ///< d, plateau width (m)
};

/// Critical depth on a plateau slope, with the wedge case that holds at the root.
struct plateau_critical_depth {
  bool exists;
  double depth;
  wedge_case mode;
  int iterations;
  std::string reason;
};

namespace detail {

constexpr double pi = 3.14159265358979323846;

inline double degrees(double radians) { return radians * 180.0 / pi; }

inline std::string deg_text(double radians) {
  std::ostringstream os;
  os.precision(6);
  os << degrees(radians) << " deg";
  return os.str();
}

inline void require_acute(const char* name, double angle) {
  fdem::detail::require(std::isfinite(angle) && angle > 0.0 && angle < pi / 2, name, angle,
                        "must be an angle in (0, pi/2) rad");
}

inline void require_strength(const joint_strength& s) {
  fdem::detail::require_non_negative("strength.cohesion", s.cohesion);
  fdem::detail::require(
      std::isfinite(s.friction_angle) && s.friction_angle >= 0.0 && s.friction_angle < pi / 2,
      "strength.friction_angle", s.friction_angle, "must be an angle in [0, pi/2) rad");
}

inline void require_slope(const plateau_slope& s) {
  require_acute("slope.alpha", s.alpha);
  fdem::detail::require_positive("slope.width", s.width);
  fdem::detail::require(std::isfinite(s.plateau) && s.plateau >= 0.0 && s.plateau < s.width,
                        "slope.plateau", s.plateau, "must be finite and in [0, slope.width)");
  fdem::detail::require_positive("slope.height", s.height);
  const double expected = (s.width - s.plateau) * std::tan(s.alpha);
  fdem::detail::require(std::abs(s.height - expected) <= 1e-9 * std::max(s.height, s.width),
                        "slope.height", s.height,
                        "must equal (slope.width - slope.plateau) * tan(slope.alpha)");
}

/// Depths a hair above Z_L pass: Z_L = (Y_L - d) tan alpha rounds (50 tan 45 deg < 50).
inline bool depth_within_slope(const plateau_slope& s, double depth) {
  return depth <= s.height * (1 + 1e-12);
}

inline void require_depth_on_slope(const plateau_slope& s, double depth) {
  fdem::detail::require(std::isfinite(depth) && depth > 0.0 && depth_within_slope(s, depth),
                        "depth", depth,
                        "must be in (0, slope.height]: the cut cannot be deeper than the slope");
}

/// y where the plane through the cut's foot reaches the crest level Z_L.
inline double plateau_exit_y(const plateau_slope& s, double theta, double depth) {
  return depth / std::tan(s.alpha) + s.height / std::tan(theta);
}

inline std::string never_slides_reason(double theta, double phi) {
  return "theta <= phi: the slope never slides on this plane, no critical depth (theta = " +
         deg_text(theta) + ", phi = " + deg_text(phi) + ")";
}

} // namespace detail

/// Eq. 6: area of the triangular wedge ABC (m^2); needs theta > alpha so that the plane exits on
/// the face.
inline double triangular_wedge_area(double alpha, double theta, double depth) {
  detail::require_acute("alpha", alpha);
  detail::require_acute("theta", theta);
  fdem::detail::require(theta > alpha, "theta", theta,
                        "must exceed alpha: a plane no steeper than the face cuts off no triangle");
  fdem::detail::require_positive("depth", depth);
  return 0.5 * depth * depth / (std::tan(theta) - std::tan(alpha));
}

/// Eq. 7: weight of the triangular wedge per unit length along strike (N/m).
inline double triangular_wedge_weight(double alpha, double theta, double depth,
                                      double unit_weight) {
  fdem::detail::require_positive("unit_weight", unit_weight);
  return unit_weight * triangular_wedge_area(alpha, theta, depth);
}

/// Length AC of the sliding surface of the triangular wedge (m).
inline double triangular_sliding_length(double alpha, double theta, double depth) {
  triangular_wedge_area(alpha, theta, depth); // validation
  return depth / (std::sin(theta) - std::cos(theta) * std::tan(alpha));
}

/// Eq. 8, first (physical) form: (c AC + G cos theta tan phi) / (G sin theta).
inline double factor_of_safety_triangle(double alpha, double theta, double depth,
                                        const joint_strength& strength, double unit_weight) {
  detail::require_strength(strength);
  const double weight = triangular_wedge_weight(alpha, theta, depth, unit_weight);
  const double length = triangular_sliding_length(alpha, theta, depth);
  return (strength.cohesion * length +
          weight * std::cos(theta) * std::tan(strength.friction_angle)) /
         (weight * std::sin(theta));
}

/// Eq. 8, second form: 2c / (gamma D sin theta cos theta) + tan phi / tan theta. Equal to the
/// first because AC and G both carry 1 / (tan theta - tan alpha), which cancels: alpha only
/// decides whether the triangle exists (theta > alpha), not its factor of safety.
inline double factor_of_safety_triangle_simplified(double theta, double depth,
                                                   const joint_strength& strength,
                                                   double unit_weight) {
  detail::require_acute("theta", theta);
  fdem::detail::require_positive("depth", depth);
  detail::require_strength(strength);
  fdem::detail::require_positive("unit_weight", unit_weight);
  return 2.0 * strength.cohesion / (unit_weight * depth * std::sin(theta) * std::cos(theta)) +
         std::tan(strength.friction_angle) / std::tan(theta);
}

/// Eqs. 9 and 11: D_s = 2c / (gamma cos^2 theta (tan theta - tan phi)); no root for theta <= phi.
inline critical_depth critical_depth_triangle(double theta, const joint_strength& strength,
                                              double unit_weight) {
  detail::require_acute("theta", theta);
  detail::require_strength(strength);
  fdem::detail::require_positive("unit_weight", unit_weight);
  const double phi = strength.friction_angle;
  if (theta <= phi) return {false, 0.0, detail::never_slides_reason(theta, phi)};
  if (strength.cohesion == 0.0)
    return {true, 0.0, "c = 0 and theta > phi: the wedge slides at any depth of cut"};
  const double c = std::cos(theta);
  return {true, 2.0 * strength.cohesion / (unit_weight * c * c * (std::tan(theta) - std::tan(phi))),
          ""};
}

/// Eq. 9 on a natural slope at alpha: also no triangular wedge when theta <= alpha.
inline critical_depth critical_depth_triangle(double alpha, double theta,
                                              const joint_strength& strength, double unit_weight) {
  detail::require_acute("alpha", alpha);
  const critical_depth result = critical_depth_triangle(theta, strength, unit_weight);
  if (theta > alpha) return result;
  const std::string why = "theta <= alpha: the plane does not daylight in the cut, it runs under "
                          "the slope face and cuts off no triangular wedge (theta = " +
                          detail::deg_text(theta) + ", alpha = " + detail::deg_text(alpha) + ")";
  return {false, 0.0, result.exists ? why : result.reason + "; also " + why};
}

/// Eq. 12: the theta that minimises Eq. 11, pi/4 + phi/2.
inline double most_dangerous_theta(double friction_angle) {
  detail::require_strength({0.0, friction_angle});
  return detail::pi / 4 + friction_angle / 2;
}

/// A validated plateau_slope with height = (width - plateau) tan alpha.
inline plateau_slope make_plateau_slope(double alpha, double width, double plateau) {
  detail::require_acute("slope.alpha", alpha);
  fdem::detail::require_positive("slope.width", width);
  plateau_slope s{alpha, (width - plateau) * std::tan(alpha), width, plateau};
  detail::require_slope(s);
  return s;
}

/// Sect. 4.5: case 1 when tan theta >= Z_L / (Y_L - d - D / tan alpha) (exit on the face), case 2
/// when Z_L / (Y_L - D / tan alpha) <= tan theta < that (exit on the plateau; the paper's lower
/// bound is strict, here the back corner itself still counts), none below (beyond the back).
inline wedge_case sliding_case(const plateau_slope& slope, double theta, double depth) {
  detail::require_slope(slope);
  detail::require_acute("theta", theta);
  detail::require_depth_on_slope(slope, depth);
  const double exit_y = detail::plateau_exit_y(slope, theta, depth);
  if (exit_y <= slope.width - slope.plateau) return wedge_case::triangle;
  if (exit_y <= slope.width) return wedge_case::quadrilateral;
  return wedge_case::none;
}

/// Eq. 13, as printed: F of the quadrilateral wedge (cut foot, cut top, crest, plateau exit)
/// sliding on a plane of length Z_L / sin theta. Its bracket is twice the wedge's area, so the
/// printed equation is exact when Z_L = (Y_L - d) tan alpha (toe at z = 0, as in Fig. 10).
/// Valid in case 2 and on its boundary with case 1, where it equals Eq. 8.
inline double factor_of_safety_quadrilateral(const plateau_slope& slope, double theta, double depth,
                                             const joint_strength& strength, double unit_weight) {
  detail::require_slope(slope);
  detail::require_acute("theta", theta);
  detail::require_depth_on_slope(slope, depth);
  detail::require_strength(strength);
  fdem::detail::require_positive("unit_weight", unit_weight);
  const double exit_y = detail::plateau_exit_y(slope, theta, depth);
  const double slack = 1e-9 * slope.width;
  fdem::detail::require(
      exit_y >= slope.width - slope.plateau - slack && exit_y <= slope.width + slack, "theta",
      theta, "must make the plane exit on the plateau (case 2) for this depth");
  const double Z = slope.height, Y = slope.width, d = slope.plateau;
  const double ta = std::tan(slope.alpha), tt = std::tan(theta), s = std::sin(theta);
  const double bracket = -depth * depth / ta + depth * (Y - d + Z / ta) + Z * (Z / tt + d - Y);
  return 2.0 * Z * strength.cohesion / (unit_weight * s * s * bracket) +
         std::tan(strength.friction_angle) / tt;
}

/// F on a plateau slope: Eq. 8 in case 1, Eq. 13 in case 2; throws when no wedge exists.
inline double factor_of_safety_plateau(const plateau_slope& slope, double theta, double depth,
                                       const joint_strength& strength, double unit_weight) {
  switch (sliding_case(slope, theta, depth)) {
  case wedge_case::triangle:
    return factor_of_safety_triangle(slope.alpha, theta, depth, strength, unit_weight);
  case wedge_case::quadrilateral:
    return factor_of_safety_quadrilateral(slope, theta, depth, strength, unit_weight);
  case wedge_case::none:
    break;
  }
  fdem::detail::require(false, "depth", depth,
                        "leaves the plane exiting beyond the fixed back boundary: no free wedge");
  return 0.0;
}

namespace detail {

/// Bisection for the depth where a decreasing F(D) crosses 1 on (0, hi], F(hi) <= 1 and
/// F(0+) = +inf; at most 200 halvings, stops early once the bracket is below `tolerance`.
template <class Fos>
double bisect_unit_crossing(const Fos& fos, double hi, double tolerance, int& iterations) {
  double lo = 0.0;
  iterations = 0;
  while (hi - lo > tolerance && iterations < 200) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    ++iterations;
    (fos(mid) > 1.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

} // namespace detail

/// Depth (m) where F = 1 on a plateau slope (Eq. 8 or Eq. 13, whichever case holds), found by
/// bisection to `tolerance` (m). F decreases with D in both cases (the wedge grows, the sliding
/// length in case 2 does not), so the root is unique. Depths are limited to the slope height
/// and to planes that exit before the back boundary.
inline plateau_critical_depth critical_depth_plateau(const plateau_slope& slope, double theta,
                                                     const joint_strength& strength,
                                                     double unit_weight, double tolerance = 1e-6) {
  detail::require_slope(slope);
  detail::require_acute("theta", theta);
  detail::require_strength(strength);
  fdem::detail::require_positive("unit_weight", unit_weight);
  fdem::detail::require_positive("tolerance", tolerance);
  const double phi = strength.friction_angle;
  if (theta <= phi)
    return {false, 0.0, wedge_case::none, 0, detail::never_slides_reason(theta, phi)};

  const double ta = std::tan(slope.alpha);
  const double back_limit = ta * (slope.width - slope.height / std::tan(theta));
  if (back_limit <= 0.0)
    return {false, 0.0, wedge_case::none, 0,
            "the plane reaches the back boundary below the crest level for every depth (theta = " +
                detail::deg_text(theta) + "): no free wedge, no critical depth"};
  double max_depth = std::min(slope.height, back_limit);
  while (detail::plateau_exit_y(slope, theta, max_depth) > slope.width) // round-off only
    max_depth = std::nextafter(max_depth, 0.0);

  // Case by exit point without the none branch: max_depth may round just past the back boundary.
  const auto fos = [&](double depth) {
    const bool on_face = detail::plateau_exit_y(slope, theta, depth) <= slope.width - slope.plateau;
    if (on_face) return factor_of_safety_triangle(slope.alpha, theta, depth, strength, unit_weight);
    return factor_of_safety_quadrilateral(slope, theta, depth, strength, unit_weight);
  };
  const double fos_at_max = fos(max_depth);
  if (fos_at_max > 1.0) {
    std::ostringstream os;
    os << "F = " << fos_at_max << " > 1 at the deepest admissible cut D = " << max_depth << " m ("
       << (max_depth == slope.height ? "the cut reaches the crest"
                                     : "deeper cuts move the exit beyond the back boundary")
       << "): stable on this plane at every depth, no critical depth";
    return {false, 0.0, wedge_case::none, 0, os.str()};
  }
  if (strength.cohesion == 0.0) {
    const bool on_face = slope.height / std::tan(theta) <= slope.width - slope.plateau;
    return {true, 0.0, on_face ? wedge_case::triangle : wedge_case::quadrilateral, 0,
            "c = 0 and theta > phi: the wedge slides at any depth of cut"};
  }

  int iterations = 0;
  const double depth = detail::bisect_unit_crossing(fos, max_depth, tolerance, iterations);
  return {true, depth, sliding_case(slope, theta, depth), iterations, ""};
}

} // namespace fdem::lem
