// The loads a limit-equilibrium block carries besides its weight and the water: pseudo-static
// seismic coefficients, surcharge on the ground surface and a bolt or anchor force, with the
// conventions every method in lem/ shares (section in y-z, face toward -y, z up).
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/lem/plane_failure.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

namespace fdem::lem {

/// Pseudo-static coefficients: a horizontal body force kh W out of the face (toward -y in a
/// section) and a vertical one kv W, upward for kv > 0 (the sense that lightens the block).
struct seismic_coefficients {
  double kh = 0.0; ///< horizontal coefficient, >= 0
  double kv = 0.0; ///< vertical coefficient in (-1, 1), positive upward
};

/// How a bolt's force enters F: `active` (a tensioned anchor: its component along the sliding
/// direction reduces the driving force, F = (c A + N' tan phi) / (S - T_s)), or `passive` (a
/// grouted bolt that works only once the block moves: that component adds to the resistance,
/// F = (c A + N' tan phi + T_s) / S). Its normal component raises N' in both. A passive bolt
/// with T_s < 0 (pointing along the motion, which would shorten it) is refused.
enum class anchor_mode { active, passive };

/// A bolt or anchor in a section: tension `force` per metre along strike (N/m; the force of one
/// bolt over the row spacing) pulling the block into the slope, along a line that plunges
/// `plunge` (rad) below the horizontal toward +y (negative: the bolt rises into the slope).
struct section_anchor {
  double force = 0.0;
  double plunge = 0.0;
  anchor_mode mode = anchor_mode::active;
};

/// The same anchor given by its angle to the sliding plane's normal: `angle_from_normal` (rad)
/// is measured from the normal into the rock toward the plane's up-dip direction, so 0 is a
/// bolt square to a plane dipping at `plane_dip` and phi puts it on the friction cone's edge.
inline section_anchor anchor_from_plane_normal(double force, double angle_from_normal,
                                               double plane_dip,
                                               anchor_mode mode = anchor_mode::active) {
  return {force, 0.5 * detail::pi - plane_dip - angle_from_normal, mode};
}

/// A vertical line load on the ground surface: `force` (N/m along strike, downward) at `y` (m).
struct line_load {
  double y = 0.0;
  double force = 0.0;
};

/// A uniform vertical pressure (Pa, force per square metre of plan) on the ground surface between
/// y = from and y = to (m, from < to): a road, a crane pad, a spoil heap.
struct strip_load {
  double from = 0.0;
  double to = 0.0;
  double pressure = 0.0;
};

/// Surcharge on the ground surface; only the part that rests on the sliding block loads it.
/// Surcharge is a fixed external load: the seismic coefficients act on the rock only.
struct surcharge_loads {
  std::vector<line_load> lines;
  std::vector<strip_load> strips;
};

/// The surcharge's downward force on a stretch [from, to) of ground surface (m, in plan). A line
/// load exactly at `to` (a crack behind the block) rests on the rock behind it.
inline double surcharge_on(const surcharge_loads& s, double from, double to) {
  double total = 0.0;
  if (!(to > from)) return total;
  for (const line_load& l : s.lines)
    if (l.y >= from && l.y < to) total += l.force;
  for (const strip_load& p : s.strips)
    total += p.pressure * std::max(0.0, std::min(to, p.to) - std::max(from, p.from));
  return total;
}

namespace detail {

/// A water fill fraction in [0, 1] and a unit weight of water > 0.
inline void require_water(double fill, double unit_weight) {
  fdem::detail::require(std::isfinite(fill) && fill >= 0.0 && fill <= 1.0, "water.fill", fill,
                        "must be in [0, 1]");
  fdem::detail::require_positive("water.unit_weight", unit_weight);
}

inline void require_seismic(const seismic_coefficients& s) {
  fdem::detail::require_non_negative("seismic.kh", s.kh);
  fdem::detail::require(std::isfinite(s.kv) && s.kv > -1.0 && s.kv < 1.0, "seismic.kv", s.kv,
                        "must be in (-1, 1) (positive upward)");
}

inline void require_anchor(const section_anchor& a) {
  fdem::detail::require_non_negative("anchor.force", a.force);
  fdem::detail::require(std::isfinite(a.plunge) && std::abs(a.plunge) < 0.5 * detail::pi,
                        "anchor.plunge", a.plunge,
                        "must be in (-pi/2, pi/2) rad: the bolt points into the slope (+y)");
}

inline void require_surcharge(const surcharge_loads& s) {
  for (const line_load& l : s.lines) {
    fdem::detail::require_finite("surcharge line load y", l.y);
    fdem::detail::require_non_negative("surcharge line load force", l.force);
  }
  for (const strip_load& p : s.strips) {
    fdem::detail::require_finite("surcharge strip from", p.from);
    fdem::detail::require(std::isfinite(p.to) && p.to > p.from, "surcharge strip to", p.to,
                          "must be finite and > from: a strip needs a positive extent");
    fdem::detail::require_non_negative("surcharge strip pressure", p.pressure);
  }
}

/// Weight and seismic body force on rock of weight `weight` (N/m), in (y, z).
inline Eigen::Vector2d body_force(double weight, const seismic_coefficients& s) {
  return {-s.kh * weight, -(1.0 - s.kv) * weight};
}

/// Unit vector along which a section anchor pulls the block.
inline Eigen::Vector2d anchor_direction(const section_anchor& a) {
  return {std::cos(a.plunge), -std::sin(a.plunge)};
}

} // namespace detail
} // namespace fdem::lem
