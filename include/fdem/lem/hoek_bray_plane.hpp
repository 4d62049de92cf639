// Hoek & Bray's plane failure (Rock Slope Engineering, Wyllie & Mah's edition): a block on a
// plane through the toe of a face, with a tension crack, water in the crack and on the plane,
// pseudo-static seismic loads, surcharge and a bolt force; F, and the load at which F = target.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/geometry/polygon.hpp"
#include "fdem/lem/limit_equilibrium.hpp"
#include "fdem/lem/loads.hpp"
#include "fdem/lem/plane_failure.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace fdem::lem {

/// The textbook's section, toe at (y, z) = (0, 0), face toward -y: the face rises at psi_f to the
/// crest (H cot psi_f, H), the upper slope rises at psi_s behind it, and the sliding plane through
/// the toe dips at psi_p out of the face. It daylights when psi_p < psi_f and meets the upper
/// slope behind the crest when psi_s < psi_p.
struct plane_failure_slope {
  double height = 0.0;            ///< H: crest above the toe (m)
  double face_angle = 0.0;        ///< psi_f (rad), in (0, pi/2]
  double plane_angle = 0.0;       ///< psi_p (rad), in (psi_s, psi_f)
  double upper_slope_angle = 0.0; ///< psi_s (rad), in [0, psi_p)
};

/// Where the vertical tension crack is: none, b metres behind the crest (negative b: in the
/// face), of a given depth in the upper slope or in the face, or `critical`: the position that
/// gives the smallest F under the same loads (see plane_failure_result::note).
enum class crack_placement { none, behind_crest, depth_in_upper_slope, depth_in_face, critical };

/// A vertical tension crack from the ground surface down to the sliding plane.
struct tension_crack {
  crack_placement placement = crack_placement::none;
  double value = 0.0; ///< b (m) for behind_crest, the depth z (m) for the depth placements

  static tension_crack none() { return {}; }
  /// b (m) behind the crest, horizontally; negative b puts it in the face, -b ahead of the crest.
  static tension_crack behind_crest(double b) { return {crack_placement::behind_crest, b}; }
  /// Depth z (m) from the upper slope down to the plane.
  static tension_crack in_upper_slope(double depth) {
    return {crack_placement::depth_in_upper_slope, depth};
  }
  /// In the face, with its base on the plane z (m) below the crest level: the textbook's z for
  /// this case (the crack's own height is plane_failure_result::crack_depth); needs psi_f < pi/2.
  static tension_crack in_face(double depth) { return {crack_placement::depth_in_face, depth}; }
  /// The crack position with the smallest F.
  static tension_crack critical() { return {crack_placement::critical, 0.0}; }
};

/// The textbook's water: with a crack, water stands z_w = fill times the crack's height in it,
/// pushes the block out of the face with V = gamma_w z_w^2 / 2 and, entering the plane at the
/// crack's base, falls linearly to zero where the plane daylights, U = gamma_w z_w A / 2. Without
/// a crack, the plane carries a triangle of pressure, zero at both ends and head fill * h / 2 at
/// mid-length, h the height of the plane's exit above the toe: U = gamma_w fill h A / 4 (the
/// textbook's crackless distribution at fill = 1).
struct plane_failure_water {
  double fill = 0.0;           ///< in [0, 1]
  double unit_weight = 9.81e3; ///< gamma_w (N/m^3)
};

/// Everything but the rock's own weight.
struct plane_failure_loads {
  tension_crack crack;
  plane_failure_water water;
  seismic_coefficients seismic;
  surcharge_loads surcharge; ///< on the upper slope; the part on the block loads it
  section_anchor anchor;
};

/// F of the block and every quantity of the textbook's equation, per metre along strike.
struct plane_failure_result {
  sliding_check sliding;    ///< F, its status and N', S, the resistance
  geometry::polygon block;  ///< the block's cross-section (y, z), counter-clockwise
  double area = 0.0;        ///< m^2
  double weight = 0.0;      ///< W (N/m)
  double base_length = 0.0; ///< A, length of the sliding surface (m)
  bool has_crack = false;
  double crack_y = 0.0;            ///< the crack's y (m from the toe); the plane's exit if none
  double crack_behind_crest = 0.0; ///< b (m), negative in the face
  double crack_depth = 0.0; ///< the crack's height (m): its z in the upper slope; 0 without one
  double water_depth = 0.0; ///< z_w in the crack (m); the peak head on the plane if none
  double uplift = 0.0;      ///< U (N/m), normal to the plane
  double crack_water_force = 0.0;                         ///< V (N/m), horizontal, out of the face
  double surcharge_force = 0.0;                           ///< surcharge resting on the block (N/m)
  Eigen::Vector2d exit = Eigen::Vector2d::Zero();         ///< where the plane meets the upper slope
  Eigen::Vector2d active_force = Eigen::Vector2d::Zero(); ///< all loads but reaction and passive
  std::string note; ///< for a critical crack: how it was found, and whether F ties
};

/// The textbook's critical crack of a drained slope with a horizontal upper slope and no other
/// loads (the minimum of F over the crack position, independent of c and phi): z_c / H =
/// 1 - sqrt(cot psi_f tan psi_p) and b_c / H = sqrt(cot psi_f cot psi_p) - cot psi_f.
struct textbook_critical_crack {
  double depth;        ///< z_c (m)
  double behind_crest; ///< b_c (m)
};

namespace detail {

/// The section's key points, validated.
struct plane_section {
  double height, tan_plane, tan_upper, cot_face, crest_y, exit_y;
  double plane_angle, face_angle;
};

inline plane_section make_plane_section(const plane_failure_slope& s) {
  fdem::detail::require_positive("slope.height", s.height);
  fdem::detail::require(std::isfinite(s.face_angle) && s.face_angle > 0.0 &&
                            s.face_angle <= 0.5 * pi,
                        "slope.face_angle", s.face_angle, "must be an angle in (0, pi/2] rad");
  fdem::detail::require(std::isfinite(s.upper_slope_angle) && s.upper_slope_angle >= 0.0 &&
                            s.upper_slope_angle < 0.5 * pi,
                        "slope.upper_slope_angle", s.upper_slope_angle,
                        "must be an angle in [0, pi/2) rad");
  fdem::detail::require(std::isfinite(s.plane_angle) && s.plane_angle > 0.0 &&
                            s.plane_angle < 0.5 * pi,
                        "slope.plane_angle", s.plane_angle, "must be an angle in (0, pi/2) rad");
  fdem::detail::require(s.plane_angle < s.face_angle, "slope.plane_angle", s.plane_angle,
                        "must be less than slope.face_angle: a plane at least as steep as the "
                        "face does not daylight in it, no block can slide out");
  fdem::detail::require(s.plane_angle > s.upper_slope_angle, "slope.plane_angle", s.plane_angle,
                        "must exceed slope.upper_slope_angle: otherwise the plane never meets "
                        "the upper slope and the block behind the face is unbounded");
  plane_section p{};
  p.height = s.height;
  p.tan_plane = std::tan(s.plane_angle);
  p.tan_upper = std::tan(s.upper_slope_angle);
  p.cot_face = std::cos(s.face_angle) / std::sin(s.face_angle);
  p.crest_y = s.height * p.cot_face;
  p.exit_y = (s.height - p.crest_y * p.tan_upper) / (p.tan_plane - p.tan_upper);
  p.plane_angle = s.plane_angle;
  p.face_angle = s.face_angle;
  return p;
}

inline double ground_z(const plane_section& p, double y) {
  if (y <= p.crest_y) return p.crest_y > 0.0 ? p.height * y / p.crest_y : p.height;
  return p.height + (y - p.crest_y) * p.tan_upper;
}

/// The crack's y for every placement but none and critical.
inline double crack_y_of(const plane_section& p, const tension_crack& c) {
  const double crest_depth = p.height - p.crest_y * p.tan_plane;
  switch (c.placement) {
  case crack_placement::behind_crest: {
    fdem::detail::require_finite("crack.value (b)", c.value);
    const double y = p.crest_y + c.value;
    if (!(y > 0.0 && y < p.exit_y)) {
      std::ostringstream os;
      os << "must put the crack between the toe and the plane's exit: b in (" << -p.crest_y << ", "
         << p.exit_y - p.crest_y << ") m (negative: in the face)";
      const std::string allowed = os.str();
      fdem::detail::require(false, "crack.value (b)", c.value, allowed.c_str());
    }
    return y;
  }
  case crack_placement::depth_in_upper_slope: {
    if (!(std::isfinite(c.value) && c.value > 0.0 && c.value <= crest_depth)) {
      std::ostringstream os;
      os << "must be in (0, " << crest_depth
         << "] m: a crack in the upper slope is at most as deep as the plane under the crest";
      const std::string allowed = os.str();
      fdem::detail::require(false, "crack.value (depth)", c.value, allowed.c_str());
    }
    return (p.height - p.crest_y * p.tan_upper - c.value) / (p.tan_plane - p.tan_upper);
  }
  case crack_placement::depth_in_face: {
    fdem::detail::require(p.face_angle < 0.5 * pi, "slope.face_angle", p.face_angle,
                          "must be below pi/2 for a crack in the face: a vertical face has none");
    if (!(std::isfinite(c.value) && c.value > crest_depth && c.value < p.height)) {
      std::ostringstream os;
      os << "must be in (" << crest_depth << ", " << p.height
         << ") m: a crack in the face reaches the plane deeper below the crest than the plane "
            "under the crest, and above the toe";
      const std::string allowed = os.str();
      fdem::detail::require(false, "crack.value (depth)", c.value, allowed.c_str());
    }
    return (p.height - c.value) / p.tan_plane;
  }
  default:
    break;
  }
  return p.exit_y;
}

inline void push_distinct(geometry::polygon& poly, const Eigen::Vector2d& v) {
  if (poly.empty() || (v - poly.back()).norm() > 1e-12 * (1.0 + v.norm())) poly.push_back(v);
}

/// F with the crack at y (0 < y <= exit_y; y == exit_y is a crack of depth 0) or without one.
inline plane_failure_result plane_failure_at(const plane_section& p, const joint_strength& strength,
                                             double unit_weight, const plane_failure_loads& loads,
                                             bool has_crack, double crack_y) {
  plane_failure_result r;
  r.has_crack = has_crack;
  r.exit = {p.exit_y, p.exit_y * p.tan_plane};
  const double y = has_crack ? crack_y : p.exit_y;
  const Eigen::Vector2d bottom(y, y * p.tan_plane);
  const Eigen::Vector2d top(y, has_crack ? ground_z(p, y) : bottom.y());
  push_distinct(r.block, Eigen::Vector2d::Zero());
  push_distinct(r.block, bottom);
  push_distinct(r.block, top);
  if (y > p.crest_y) push_distinct(r.block, {p.crest_y, p.height});
  r.area = geometry::signed_area(r.block);
  r.weight = unit_weight * r.area;
  r.base_length = bottom.norm();
  r.crack_y = y;
  r.crack_behind_crest = y - p.crest_y;
  r.crack_depth = top.y() - bottom.y();

  const double gamma_w = loads.water.unit_weight;
  if (has_crack) {
    r.water_depth = loads.water.fill * r.crack_depth;
    r.uplift = 0.5 * gamma_w * r.water_depth * r.base_length;
    r.crack_water_force = 0.5 * gamma_w * r.water_depth * r.water_depth;
  } else {
    r.water_depth = 0.5 * loads.water.fill * r.exit.y();
    r.uplift = 0.5 * gamma_w * r.water_depth * r.base_length;
  }
  r.surcharge_force = y > p.crest_y ? surcharge_on(loads.surcharge, p.crest_y, y) : 0.0;

  const double s = std::sin(p.plane_angle), c = std::cos(p.plane_angle);
  const Eigen::Vector2d anchor = loads.anchor.force * anchor_direction(loads.anchor);
  const bool active = loads.anchor.mode == anchor_mode::active;
  r.active_force = body_force(r.weight, loads.seismic) + Eigen::Vector2d(0.0, -r.surcharge_force) +
                   r.uplift * Eigen::Vector2d(-s, c) + Eigen::Vector2d(-r.crack_water_force, 0.0) +
                   (active ? anchor : Eigen::Vector2d::Zero());
  r.sliding = check_sliding(r.active_force, active ? Eigen::Vector2d::Zero() : anchor,
                            p.plane_angle, r.base_length, strength);
  return r;
}

inline void require_on_upper_slope(const plane_section& p, const surcharge_loads& s) {
  const double slack = 1e-12 * p.height;
  for (const line_load& l : s.lines)
    fdem::detail::require(l.y >= p.crest_y - slack, "surcharge line load y", l.y,
                          "must be on the upper slope, at or behind the crest");
  for (const strip_load& q : s.strips)
    fdem::detail::require(q.from >= p.crest_y - slack, "surcharge strip from", q.from,
                          "must be on the upper slope, at or behind the crest");
}

inline void require_plane_failure_inputs(const joint_strength& strength, double unit_weight,
                                         const plane_failure_loads& loads) {
  require_strength(strength);
  fdem::detail::require_positive("unit_weight", unit_weight);
  require_water(loads.water.fill, loads.water.unit_weight);
  require_seismic(loads.seismic);
  require_surcharge(loads.surcharge);
  require_anchor(loads.anchor);
}

/// The critical crack: F at 400 crack positions evenly spaced over (0, exit], then a golden-section
/// search on the two intervals around the smallest sample, to 1e-10 of the exit's y.
inline plane_failure_result critical_crack(const plane_section& p, const joint_strength& strength,
                                           double unit_weight, const plane_failure_loads& loads) {
  constexpr int samples = 400;
  const auto fos_at = [&](double y) {
    return plane_failure_at(p, strength, unit_weight, loads, true, y).sliding.factor_of_safety;
  };
  int best = 1;
  double best_f = fos_at(p.exit_y / samples), worst_f = best_f;
  for (int k = 2; k <= samples; ++k) {
    const double f = fos_at(p.exit_y * k / samples);
    worst_f = std::max(worst_f, f);
    if (f < best_f) {
      best_f = f;
      best = k;
    }
  }
  double lo = p.exit_y * (best - 1) / samples,
         hi = p.exit_y * std::min(best + 1, samples) / samples;
  lo = std::max(lo, 1e-9 * p.exit_y);
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
  double fa = fos_at(a), fb = fos_at(b);
  while (hi - lo > 1e-10 * p.exit_y) {
    if (fa <= fb) {
      hi = b;
      b = a;
      fb = fa;
      a = hi - golden * (hi - lo);
      fa = fos_at(a);
    } else {
      lo = a;
      a = b;
      fa = fb;
      b = lo + golden * (hi - lo);
      fb = fos_at(b);
    }
  }
  double y = 0.5 * (lo + hi);
  if (best_f < fos_at(y)) y = p.exit_y * best / samples;
  plane_failure_result r = plane_failure_at(p, strength, unit_weight, loads, true, y);
  std::ostringstream os;
  os << "critical crack: smallest F over 400 crack positions in (0, " << p.exit_y
     << "] m, refined by golden section to 1e-10 of that";
  if (worst_f - best_f <= 1e-12 * std::abs(best_f))
    os << "; F is the same at every position (e.g. c = 0, dry, no anchor), so the position is "
          "arbitrary";
  if (r.crack_depth <= 1e-9 * p.height) os << "; the smallest F is that of no crack";
  r.note = os.str();
  return r;
}

} // namespace detail

/// F of Hoek & Bray's plane failure. Every load (W with kh and kv, the surcharge on the block,
/// U normal to the plane, V out of the face, an active anchor) is summed as a force in the section
/// and resolved normal to the plane (N') and down its dip (S): F = (c A + N' tan phi) / S; a
/// passive anchor adds its normal component to N' and its up-dip one to the resistance. With W, U,
/// V and kh alone this is the textbook's F = (c A + (W (cos psi_p - kh sin psi_p) - U - V sin
/// psi_p) tan phi) / (W (sin psi_p + kh cos psi_p) + V cos psi_p). Throws invalid_parameter for an
/// impossible section, crack or load; a block that lifts off or is not driven is in `sliding`.
inline plane_failure_result analyse_plane_failure(const plane_failure_slope& slope,
                                                  const joint_strength& strength,
                                                  double unit_weight,
                                                  const plane_failure_loads& loads) {
  const detail::plane_section p = detail::make_plane_section(slope);
  detail::require_plane_failure_inputs(strength, unit_weight, loads);
  detail::require_on_upper_slope(p, loads.surcharge);
  switch (loads.crack.placement) {
  case crack_placement::none:
    return detail::plane_failure_at(p, strength, unit_weight, loads, false, p.exit_y);
  case crack_placement::critical:
    return detail::critical_crack(p, strength, unit_weight, loads);
  default:
    return detail::plane_failure_at(p, strength, unit_weight, loads, true,
                                    detail::crack_y_of(p, loads.crack));
  }
}

/// The textbook's section as a polygon (counter-clockwise, toe at the origin) for the polygon LEM
/// or a DEM scene: rock from y = -base_depth (a strip in front of the toe) to `back_y` behind it,
/// down to z = -base_depth, under the face and the upper slope.
inline geometry::polygon plane_failure_section(const plane_failure_slope& slope, double base_depth,
                                               double back_y) {
  const detail::plane_section p = detail::make_plane_section(slope);
  fdem::detail::require_positive("base_depth", base_depth);
  fdem::detail::require(std::isfinite(back_y) && back_y > p.exit_y, "back_y", back_y,
                        "must lie behind the plane's exit on the upper slope");
  return {{-base_depth, -base_depth},
          {back_y, -base_depth},
          {back_y, detail::ground_z(p, back_y)},
          {p.crest_y, p.height},
          {0.0, 0.0},
          {-base_depth, 0.0}};
}

/// The textbook's closed-form critical crack (drained, horizontal upper slope, no other loads).
inline textbook_critical_crack critical_crack_drained(const plane_failure_slope& slope) {
  const detail::plane_section p = detail::make_plane_section(slope);
  fdem::detail::require(slope.upper_slope_angle == 0.0, "slope.upper_slope_angle",
                        slope.upper_slope_angle,
                        "must be 0: the closed form is for a horizontal upper slope");
  const double cot_p = 1.0 / p.tan_plane;
  return {p.height * (1.0 - std::sqrt(p.cot_face * p.tan_plane)),
          p.height * (std::sqrt(p.cot_face * cot_p) - p.cot_face)};
}

/// The water fill fraction (of the crack, or of the no-crack distribution) at which F falls to
/// `target` (default 1), by bisection on [0, 1] to `tolerance`; F falls as the fill rises. The
/// loads' own water.fill is ignored.
inline lem_root plane_failure_fill_for_fos(const plane_failure_slope& slope,
                                           const joint_strength& strength, double unit_weight,
                                           plane_failure_loads loads, double target = 1.0,
                                           double tolerance = 1e-10) {
  return detail::fill_for_fos(
      [&](double fill) {
        loads.water.fill = fill;
        return analyse_plane_failure(slope, strength, unit_weight, loads).sliding.factor_of_safety;
      },
      target, tolerance);
}

/// The yield acceleration: the kh (kv as given) at which F falls to `target` (default 1), by
/// bisection to `tolerance` (see detail::yield_kh for the bracket). The loads' own seismic.kh is
/// ignored.
inline lem_root plane_failure_yield_kh(const plane_failure_slope& slope,
                                       const joint_strength& strength, double unit_weight,
                                       plane_failure_loads loads, double target = 1.0,
                                       double tolerance = 1e-10) {
  return detail::yield_kh(
      [&](double kh) {
        loads.seismic.kh = kh;
        return analyse_plane_failure(slope, strength, unit_weight, loads).sliding.factor_of_safety;
      },
      target, tolerance);
}

/// The anchor force T (N/m, at the loads' anchor plunge and mode) that brings F to `target`, by
/// bisection to `relative_tolerance` (see detail::force_for_fos for the bracket); T = 0 when F
/// already reaches the target. The loads' own anchor.force is ignored.
inline lem_root plane_failure_anchor_force_for_fos(const plane_failure_slope& slope,
                                                   const joint_strength& strength,
                                                   double unit_weight, plane_failure_loads loads,
                                                   double target,
                                                   double relative_tolerance = 1e-12) {
  loads.anchor.force = 0.0;
  const double weight = analyse_plane_failure(slope, strength, unit_weight, loads).weight;
  return detail::force_for_fos(
      [&](double force) {
        loads.anchor.force = force;
        return analyse_plane_failure(slope, strength, unit_weight, loads).sliding.factor_of_safety;
      },
      weight, target, relative_tolerance, "anchor.force");
}

} // namespace fdem::lem
