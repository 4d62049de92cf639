// Hoek & Bray's wedge (Rock Slope Engineering, Wyllie & Mah's edition; Swedge's problem): the
// tetrahedron cut off by two joint planes, the slope face and the upper slope, with the textbook's
// water pressure, pseudo-static loads and an anchor; F with the sliding-mode and lift-off checks.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/lem/limit_equilibrium.hpp"
#include "fdem/lem/loads.hpp"
#include "fdem/lem/plane_failure.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <sstream>
#include <string>

namespace fdem::lem {

/// A plane by dip (rad, from the horizontal) and dip direction (rad, clockwise from north), in the
/// frame x east, y north, z up: a face dipping toward pi (south) looks toward -y, as in a section.
struct plane_orientation {
  double dip = 0.0;
  double dip_direction = 0.0;
};

/// Unit normal of a plane, pointing up (toward the air above a face, into the rock above a joint).
inline Eigen::Vector3d upward_normal(const plane_orientation& p) {
  return {std::sin(p.dip) * std::sin(p.dip_direction), std::sin(p.dip) * std::cos(p.dip_direction),
          std::cos(p.dip)};
}

/// The plane_orientation of a plane with normal `n` (either sense, need not be unit): dip from
/// the upward normal's tilt, dip direction from its horizontal part (0 for a horizontal plane).
inline plane_orientation orientation_of(const Eigen::Vector3d& n) {
  fdem::detail::require(n.allFinite() && n.norm() > 0.0, "normal", n.transpose(),
                        "must be finite and non-zero");
  const Eigen::Vector3d up = n.z() < 0.0 ? Eigen::Vector3d(-n.normalized()) : n.normalized();
  const double horizontal = std::hypot(up.x(), up.y());
  double direction = horizontal > 0.0 ? std::atan2(up.x(), up.y()) : 0.0;
  if (direction < 0.0) direction += 2.0 * detail::pi;
  return {std::atan2(horizontal, up.z()), direction};
}

/// The wedge's planes and size: the line of intersection of joint planes a and b daylights in the
/// face at the origin and rises to the upper slope `height` metres above it (the textbook's H).
struct wedge_slope {
  plane_orientation plane_a, plane_b, face, upper_slope;
  double height = 0.0; ///< vertical rise of the line of intersection across the wedge (m)
};

/// The wedge of a slope whose face rises `face_height` (m) above the point where the line of
/// intersection daylights, measured straight up the face's dip line through that point to the
/// crest: the line's rise to the upper slope, the textbook's H, follows (equal to face_height
/// under a horizontal upper slope, higher under one that rises behind the crest).
inline wedge_slope wedge_from_face_height(const plane_orientation& plane_a,
                                          const plane_orientation& plane_b,
                                          const plane_orientation& face,
                                          const plane_orientation& upper_slope,
                                          double face_height) {
  fdem::detail::require_positive("face_height", face_height);
  fdem::detail::require(std::isfinite(face.dip) && face.dip > 0.0 && face.dip <= 0.5 * detail::pi,
                        "face.dip", face.dip, "must be a dip in (0, pi/2] rad");
  const Eigen::Vector3d na = upward_normal(plane_a), nb = upward_normal(plane_b);
  const Eigen::Vector3d nu = upward_normal(upper_slope);
  const Eigen::Vector3d up_face(-std::sin(face.dip_direction) * std::cos(face.dip),
                                -std::cos(face.dip_direction) * std::cos(face.dip),
                                std::sin(face.dip));
  const Eigen::Vector3d crest = up_face * (face_height / std::sin(face.dip));
  Eigen::Vector3d line = na.cross(nb);
  fdem::detail::require(line.norm() > 1e-9, "plane_b", line.norm(),
                        "must not be parallel to plane_a: parallel planes form no wedge");
  if (line.z() > 0.0) line = -line;
  const double rate = -nu.dot(line); // upward along the line, toward the upper slope
  fdem::detail::require(rate > 1e-12, "line of intersection", line.transpose(),
                        "must plunge more steeply than the upper slope in its own direction: "
                        "otherwise it never meets the upper slope");
  const double t = nu.dot(crest) / rate;
  return {plane_a, plane_b, face, upper_slope, -line.z() * t};
}

/// The textbook's water: the wedge saturated, pressure zero along the traces of the planes on the
/// face and the upper slope and greatest, fill * gamma_w H / 2, at the middle of the line of
/// intersection, linear in between; so U = fill gamma_w H A / 6 on each plane of area A, along its
/// normal. `fill` scales that distribution (1: the textbook's saturated wedge); it is not a lower
/// water table.
struct wedge_water {
  double fill = 0.0;           ///< in [0, 1]
  double unit_weight = 9.81e3; ///< gamma_w (N/m^3)
};

/// The horizontal seismic force's azimuth: out of the face (its dip direction, default, as the
/// runner's scenes), along the trend of the line of intersection (Swedge's choice), or given.
enum class seismic_heading { out_of_face, along_intersection, azimuth };

/// An anchor pulling the wedge with `force` (N) along trend (rad, clockwise from north) and plunge
/// (rad, below the horizontal), active or passive as in a section (lem/loads.hpp).
struct wedge_anchor {
  double force = 0.0;
  double trend = 0.0;
  double plunge = 0.0;
  anchor_mode mode = anchor_mode::active;
};

/// Every load on the wedge besides its weight.
struct wedge_loads {
  wedge_water water;
  seismic_coefficients seismic;
  seismic_heading heading = seismic_heading::out_of_face;
  double heading_azimuth = 0.0; ///< rad, clockwise from north, for seismic_heading::azimuth
  wedge_anchor anchor;
  /// uniform vertical pressure (Pa per square metre of plan) on the wedge's upper-slope face: a
  /// surcharge spread over the whole top of the wedge; like external_force, no kh or kv on it
  double surcharge_pressure = 0.0;
  Eigen::Vector3d external_force =
      Eigen::Vector3d::Zero(); ///< any other load, e.g. a line load (N)
};

/// How the wedge moves: along the line of intersection on both planes, on plane a or b alone
/// (contact with the other opens), off both planes (F = 0), or not at all (F = +inf).
enum class wedge_mode { both_planes, plane_a, plane_b, lifts_off, not_driven };

/// F of the wedge and the quantities it comes from (N, m, m^2, m^3).
struct wedge_result {
  double factor_of_safety = 0.0;
  wedge_mode mode = wedge_mode::both_planes;
  std::string message; ///< empty when sliding; the reason otherwise
  /// the origin (the line of intersection at the face), its upper end on the upper slope, and
  /// the crest points where plane a, then plane b, meet the face and the upper slope
  std::array<Eigen::Vector3d, 4> vertices;
  double volume = 0.0, weight = 0.0;
  double area_a = 0.0, area_b = 0.0;
  double water_force_a = 0.0, water_force_b = 0.0; ///< U_a, U_b
  double surcharge_force = 0.0; ///< the surcharge pressure times the top face's plan area (N)
  double normal_a = 0.0, normal_b = 0.0; ///< effective normal forces in the mode found
  double driving_force = 0.0, resisting_force = 0.0;
  Eigen::Vector3d intersection = Eigen::Vector3d::Zero(); ///< unit, down the plunge
  double intersection_plunge = 0.0, intersection_trend = 0.0;
  Eigen::Vector3d sliding_direction = Eigen::Vector3d::Zero();
  Eigen::Vector3d active_force = Eigen::Vector3d::Zero(); ///< all loads but reactions, passive
};

namespace detail {

inline void require_orientation(const char* name, const plane_orientation& p, bool may_be_flat) {
  fdem::detail::require(std::isfinite(p.dip) && p.dip >= 0.0 && p.dip <= 0.5 * pi &&
                            (may_be_flat || p.dip > 0.0),
                        name, p.dip,
                        may_be_flat ? "must be a dip in [0, pi/2] rad"
                                    : "must be a dip in (0, "
                                      "pi/2] rad");
  fdem::detail::require_finite(name, p.dip_direction);
}

/// The point on planes n1.x = d1, n2.x = d2, n3.x = d3; throws when they meet in no point.
inline Eigen::Vector3d meet(const Eigen::Vector3d& n1, double d1, const Eigen::Vector3d& n2,
                            double d2, const Eigen::Vector3d& n3, double d3, const char* which) {
  const double det = n1.dot(n2.cross(n3));
  fdem::detail::require(std::abs(det) > 1e-9, which, det,
                        "must be non-zero: these three planes meet in no single point, the wedge "
                        "has no crest corner there");
  return (d1 * n2.cross(n3) + d2 * n3.cross(n1) + d3 * n1.cross(n2)) / det;
}

inline Eigen::Vector3d horizontal(double azimuth) {
  return {std::sin(azimuth), std::cos(azimuth), 0.0};
}

inline void require_wedge_inputs(const joint_strength& a, const joint_strength& b,
                                 double unit_weight, const wedge_loads& loads) {
  require_strength(a);
  require_strength(b);
  fdem::detail::require_positive("unit_weight", unit_weight);
  require_water(loads.water.fill, loads.water.unit_weight);
  require_seismic(loads.seismic);
  fdem::detail::require_finite("heading_azimuth", loads.heading_azimuth);
  fdem::detail::require_non_negative("anchor.force", loads.anchor.force);
  fdem::detail::require_finite("anchor.trend", loads.anchor.trend);
  fdem::detail::require(std::isfinite(loads.anchor.plunge) &&
                            std::abs(loads.anchor.plunge) <= 0.5 * pi,
                        "anchor.plunge", loads.anchor.plunge, "must be in [-pi/2, pi/2] rad");
  fdem::detail::require_non_negative("surcharge_pressure", loads.surcharge_pressure);
  fdem::detail::require(loads.external_force.allFinite(), "external_force",
                        loads.external_force.transpose(), "must be finite");
}

/// The tetrahedron's corners, areas and volume into `r`; throws for planes that make no wedge.
inline void wedge_geometry(const wedge_slope& s, wedge_result& r) {
  require_orientation("plane_a.dip", s.plane_a, false);
  require_orientation("plane_b.dip", s.plane_b, false);
  require_orientation("face.dip", s.face, false);
  require_orientation("upper_slope.dip", s.upper_slope, true);
  fdem::detail::require_positive("height", s.height);
  const Eigen::Vector3d na = upward_normal(s.plane_a), nb = upward_normal(s.plane_b);
  const Eigen::Vector3d nf = upward_normal(s.face), nu = upward_normal(s.upper_slope);
  Eigen::Vector3d line = na.cross(nb);
  fdem::detail::require(line.norm() > 1e-9, "plane_b", line.norm(),
                        "must not be parallel to plane_a: parallel planes form no wedge");
  line.normalize();
  if (line.z() > 0.0) line = -line;
  fdem::detail::require(line.z() < -1e-9, "line of intersection plunge", -line.z(),
                        "must be > 0: a horizontal line of intersection cannot slide out");
  fdem::detail::require(nf.dot(line) > 1e-12, "line of intersection", line.transpose(),
                        "must daylight in the face: it plunges more steeply than the face in its "
                        "own direction, or away from the face");
  const Eigen::Vector3d top = -line * (s.height / -line.z());
  fdem::detail::require(nu.dot(line) < -1e-12, "line of intersection", line.transpose(),
                        "must plunge more steeply than the upper slope in its own direction: "
                        "otherwise it never meets the upper slope");
  const double du = nu.dot(top);
  const Eigen::Vector3d crest_a = meet(na, 0.0, nf, 0.0, nu, du, "plane_a, face, upper slope");
  const Eigen::Vector3d crest_b = meet(nb, 0.0, nf, 0.0, nu, du, "plane_b, face, upper slope");
  const Eigen::Vector3d centroid = 0.25 * (top + crest_a + crest_b);
  const double scale = 1e-12 * s.height;
  fdem::detail::require(na.dot(centroid) > scale && nb.dot(centroid) > scale &&
                            nf.dot(centroid) < -scale && nu.dot(centroid) < du - scale,
                        "wedge centroid", centroid.transpose(),
                        "must lie above both joint planes, behind the face and under the upper "
                        "slope: these planes cut off no wedge of rock");
  r.vertices = {Eigen::Vector3d::Zero(), top, crest_a, crest_b};
  r.area_a = 0.5 * top.cross(crest_a).norm();
  r.area_b = 0.5 * top.cross(crest_b).norm();
  r.volume = std::abs(top.dot(crest_a.cross(crest_b))) / 6.0;
  r.intersection = line;
  r.intersection_plunge = std::asin(-line.z());
  r.intersection_trend = std::atan2(line.x(), line.y());
  if (r.intersection_trend < 0.0) r.intersection_trend += 2.0 * pi;
}

inline void set_wedge_outcome(wedge_result& r, wedge_mode mode, const sliding_check& c) {
  r.mode = c.status == sliding_status::lifts_off    ? wedge_mode::lifts_off
           : c.status == sliding_status::not_driven ? wedge_mode::not_driven
                                                    : mode;
  r.factor_of_safety = c.factor_of_safety;
  r.driving_force = c.driving_force;
  r.resisting_force = c.resisting_force;
  r.message = c.message;
}

} // namespace detail

/// F of the wedge. The loads (W with kh and kv, water U_a, U_b along the planes' normals, the
/// external force, an active anchor) sum to R. Written in the basis (n_a, n_b, i) of the planes'
/// normals and the line of intersection, R = -N_a n_a - N_b n_b + S i; with N_a, N_b >= 0 the
/// wedge slides along i on both planes, F = (c_a A_a + c_b A_b + N_a tan phi_a + N_b tan phi_b)
/// / S. Otherwise it slides on one plane alone, if R presses on it (N = -R.n > 0) and the motion
/// along R's component in that plane opens the other; otherwise it lifts off (F = 0). A passive
/// anchor adds to the normal forces and, by its component against the motion, to the resistance.
/// Throws invalid_parameter for planes that cut off no wedge or for a bad load.
inline wedge_result analyse_wedge(const wedge_slope& slope, const joint_strength& plane_a,
                                  const joint_strength& plane_b, double unit_weight,
                                  const wedge_loads& loads) {
  detail::require_wedge_inputs(plane_a, plane_b, unit_weight, loads);
  wedge_result r;
  detail::wedge_geometry(slope, r);
  const Eigen::Vector3d na = upward_normal(slope.plane_a), nb = upward_normal(slope.plane_b);
  const Eigen::Vector3d& line = r.intersection;
  r.weight = unit_weight * r.volume;
  const double peak = loads.water.fill * loads.water.unit_weight * slope.height / 2.0;
  r.water_force_a = peak * r.area_a / 3.0;
  r.water_force_b = peak * r.area_b / 3.0;

  const Eigen::Vector3d& top = r.vertices[1];
  const Eigen::Vector3d top_normal = (r.vertices[2] - top).cross(r.vertices[3] - top);
  r.surcharge_force = loads.surcharge_pressure * 0.5 * std::abs(top_normal.z());
  Eigen::Vector3d heading = detail::horizontal(slope.face.dip_direction);
  if (loads.heading == seismic_heading::azimuth)
    heading = detail::horizontal(loads.heading_azimuth);
  if (loads.heading == seismic_heading::along_intersection)
    heading = detail::horizontal(r.intersection_trend);
  const wedge_anchor& t = loads.anchor;
  const Eigen::Vector3d anchor =
      t.force * Eigen::Vector3d(std::sin(t.trend) * std::cos(t.plunge),
                                std::cos(t.trend) * std::cos(t.plunge), -std::sin(t.plunge));
  const bool active = t.mode == anchor_mode::active;
  const Eigen::Vector3d passive = active ? Eigen::Vector3d::Zero() : anchor;
  r.active_force = loads.seismic.kh * r.weight * heading +
                   Eigen::Vector3d(0.0, 0.0, -(1.0 - loads.seismic.kv) * r.weight) +
                   r.water_force_a * na + r.water_force_b * nb + loads.external_force -
                   r.surcharge_force * Eigen::Vector3d::UnitZ() +
                   (active ? anchor : Eigen::Vector3d::Zero());
  const Eigen::Vector3d pressing = r.active_force + passive;
  const double scale = r.active_force.norm() + passive.norm();
  const double slack = detail::force_round_off * scale;
  const double ta = std::tan(plane_a.friction_angle), tb = std::tan(plane_b.friction_angle);

  // Both planes: R = -N_a n_a - N_b n_b + S i, solved with the reciprocal basis.
  const Eigen::Vector3d ra = nb.cross(line), rb = na.cross(line), ri = na.cross(nb);
  const double na_both = -pressing.dot(ra) / na.dot(ra), nb_both = -pressing.dot(rb) / nb.dot(rb);
  if (na_both >= -slack && nb_both >= -slack) {
    r.normal_a = std::max(na_both, 0.0);
    r.normal_b = std::max(nb_both, 0.0);
    r.sliding_direction = line;
    const double driving = r.active_force.dot(ri) / line.dot(ri);
    const double passive_share = -passive.dot(ri) / line.dot(ri);
    detail::require_passive_share(passive_share, scale);
    // Both planes' friction goes in as the share beside cohesion: N' >= 0 is checked above.
    sliding_check c = detail::finish_sliding_check(
        0.0, driving, plane_a.cohesion * r.area_a + plane_b.cohesion * r.area_b, 0.0,
        r.normal_a * ta + r.normal_b * tb + passive_share, scale);
    detail::set_wedge_outcome(r, wedge_mode::both_planes, c);
    return r;
  }
  // One plane alone: it must be pressed, and the motion in it must open the other.
  // The plane the two-plane solution pulls away from is the less likely support: try it last.
  const bool a_first = na_both >= nb_both;
  for (const bool on_a : {a_first, !a_first}) {
    const Eigen::Vector3d& n = on_a ? na : nb;
    const Eigen::Vector3d& other = on_a ? nb : na;
    const double normal = -pressing.dot(n);
    const Eigen::Vector3d tangential = r.active_force - r.active_force.dot(n) * n;
    if (normal < -slack) continue;
    if (tangential.norm() > slack && tangential.dot(other) < -slack) continue;
    const Eigen::Vector3d direction =
        tangential.norm() > slack ? Eigen::Vector3d(tangential.normalized()) : line;
    r.sliding_direction = direction;
    (on_a ? r.normal_a : r.normal_b) = std::max(normal, 0.0);
    const joint_strength& j = on_a ? plane_a : plane_b;
    sliding_check c = detail::finish_sliding_check(
        normal, tangential.norm(), j.cohesion * (on_a ? r.area_a : r.area_b),
        std::tan(j.friction_angle), -passive.dot(direction), scale);
    detail::set_wedge_outcome(r, on_a ? wedge_mode::plane_a : wedge_mode::plane_b, c);
    return r;
  }
  r.mode = wedge_mode::lifts_off;
  r.factor_of_safety = 0.0;
  std::ostringstream os;
  os << "the wedge lifts off both planes: on both, the normal forces would be " << na_both
     << " N on plane a and " << nb_both << " N on plane b, and neither plane alone holds it; F = 0";
  r.message = os.str();
  return r;
}

/// The water fill at which the wedge's F falls to `target` (default 1), by bisection on [0, 1].
inline lem_root wedge_fill_for_fos(const wedge_slope& slope, const joint_strength& plane_a,
                                   const joint_strength& plane_b, double unit_weight,
                                   wedge_loads loads, double target = 1.0,
                                   double tolerance = 1e-10) {
  return detail::fill_for_fos(
      [&](double fill) {
        loads.water.fill = fill;
        return analyse_wedge(slope, plane_a, plane_b, unit_weight, loads).factor_of_safety;
      },
      target, tolerance);
}

/// The wedge's yield acceleration: the kh (heading and kv as given) at which F falls to `target`.
inline lem_root wedge_yield_kh(const wedge_slope& slope, const joint_strength& plane_a,
                               const joint_strength& plane_b, double unit_weight, wedge_loads loads,
                               double target = 1.0, double tolerance = 1e-10) {
  return detail::yield_kh(
      [&](double kh) {
        loads.seismic.kh = kh;
        return analyse_wedge(slope, plane_a, plane_b, unit_weight, loads).factor_of_safety;
      },
      target, tolerance);
}

/// The anchor force (N, at the loads' anchor trend, plunge and mode) that brings F to `target`.
inline lem_root wedge_anchor_force_for_fos(const wedge_slope& slope, const joint_strength& plane_a,
                                           const joint_strength& plane_b, double unit_weight,
                                           wedge_loads loads, double target,
                                           double relative_tolerance = 1e-12) {
  loads.anchor.force = 0.0;
  const double weight = analyse_wedge(slope, plane_a, plane_b, unit_weight, loads).weight;
  return detail::force_for_fos(
      [&](double force) {
        loads.anchor.force = force;
        return analyse_wedge(slope, plane_a, plane_b, unit_weight, loads).factor_of_safety;
      },
      weight, target, relative_tolerance, "anchor.force");
}

} // namespace fdem::lem
