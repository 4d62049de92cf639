// The step every limit-equilibrium method in lem/ ends with: the loads on a rigid block resolved
// onto its sliding plane into N' and S, F = resistance / S with the lift-off and not-driven cases
// said in words, and the bisection that finds the load at which F reaches a target.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/lem/plane_failure.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace fdem::lem {

/// What F means for a block: `sliding` (F = resistance / driving force, finite and >= 0),
/// `not_driven` (the loads push the block up the plane or not along it at all: F = +inf; a
/// failure up the plane is not checked) or `lifts_off` (the effective normal force is negative:
/// nothing holds the block on the plane, F = 0 by convention, as in Swedge).
enum class sliding_status { sliding, not_driven, lifts_off };

/// F of a block on one plane and the forces it comes from (N/m in a section, N in 3D).
struct sliding_check {
  double factor_of_safety = 0.0;
  sliding_status status = sliding_status::sliding;
  double normal_force = 0.0;    ///< effective normal force N' pressing the block on the plane
  double driving_force = 0.0;   ///< component S of the active loads along the sliding direction
  double resisting_force = 0.0; ///< c A + N' tan phi, plus a passive anchor's share
  std::string message;          ///< empty when sliding; the reason otherwise
};

/// A solver's answer: the load `value` at which F = target, when `exists`; otherwise `reason`
/// says why (F on the same side of the target over the whole admissible range, with its values).
/// When F jumps past the target (a lift-off), `exists` holds, `value` is the jump and `reason`
/// says so.
struct lem_root {
  bool exists = false;
  double value = 0.0;
  double factor_of_safety = 0.0; ///< F at `value` (the target to the solver's tolerance)
  int iterations = 0;
  std::string reason;
};

namespace detail {

/// Lift-off and driving-force thresholds: round-off of the force sums, relative to their size.
constexpr double force_round_off = 1e-12;

/// A passive bolt works by the block's motion stretching it: its share of the resistance is its
/// component against the motion, which must not be negative.
inline void require_passive_share(double passive_share, double scale) {
  fdem::detail::require(passive_share >= -force_round_off * scale,
                        "passive anchor's component against the sliding", passive_share,
                        "must be >= 0: this bolt points along the motion, which would shorten "
                        "it; a passive bolt carries tension only (turn it, or make it active)");
}

inline sliding_check finish_sliding_check(double normal, double driving, double cohesive,
                                          double tan_phi, double passive_share, double scale) {
  require_passive_share(passive_share, scale);
  sliding_check out;
  out.driving_force = driving;
  const double slack = force_round_off * scale;
  if (normal < -slack) {
    out.normal_force = normal;
    out.status = sliding_status::lifts_off;
    out.factor_of_safety = 0.0;
    std::ostringstream os;
    os << "the block lifts off its plane: effective normal force " << normal
       << " < 0 (water, seismic or anchor forces exceed what presses it on the plane); F = 0";
    out.message = os.str();
    return out;
  }
  out.normal_force = std::max(normal, 0.0);
  out.resisting_force = cohesive + out.normal_force * tan_phi + passive_share;
  if (driving <= slack) {
    out.status = sliding_status::not_driven;
    out.factor_of_safety = std::numeric_limits<double>::infinity();
    std::ostringstream os;
    os << "nothing drives the block down the plane: driving force " << driving
       << " <= 0; F = +inf (sliding up the plane is not checked)";
    out.message = os.str();
    return out;
  }
  out.factor_of_safety = out.resisting_force / driving;
  return out;
}

} // namespace detail

/// Resolves the loads on a block resting on a plane of the y-z section that dips at `theta`
/// toward -y, with a sliding surface of length `base_length` (m). `active` is the sum of every
/// load but the plane's reaction and a passive anchor (weight, seismic, water, surcharge, an
/// active anchor); `passive` is a passive anchor's force, whose normal component adds to N' and
/// whose up-dip component adds to the resistance.
inline sliding_check check_sliding(const Eigen::Vector2d& active, const Eigen::Vector2d& passive,
                                   double theta, double base_length,
                                   const joint_strength& strength) {
  const Eigen::Vector2d down_dip(-std::cos(theta), -std::sin(theta));
  const Eigen::Vector2d into_plane(std::sin(theta), -std::cos(theta));
  const double normal = (active + passive).dot(into_plane);
  return detail::finish_sliding_check(normal, active.dot(down_dip), strength.cohesion * base_length,
                                      std::tan(strength.friction_angle), -passive.dot(down_dip),
                                      active.norm() + passive.norm());
}

/// Bisection on [lo, hi] for the x where fos(x) crosses `target`, for F monotone in x (either
/// sense): the public building block of every solver here, for a load of the caller's own (a
/// phreatic level, a surcharge); stops when the bracket is below `tolerance` (absolute, in x's
/// unit) or after 200 halvings. `what` names the variable in the reason when both ends lie on one
/// side.
template <class Fos>
lem_root solve_for_fos(const Fos& fos, double lo, double hi, double target, const char* what,
                       double tolerance) {
  fdem::detail::require_finite("lo", lo);
  fdem::detail::require(std::isfinite(hi) && hi > lo, "hi", hi, "must be finite and > lo");
  fdem::detail::require(target > 0.0 && std::isfinite(target), "target_fos", target,
                        "must be finite and > 0");
  fdem::detail::require_positive("tolerance", tolerance);
  lem_root out;
  const double f_lo = fos(lo), f_hi = fos(hi);
  if (f_lo == target || f_hi == target) {
    out.exists = true;
    out.value = f_lo == target ? lo : hi;
    out.factor_of_safety = target;
    return out;
  }
  if ((f_lo > target) == (f_hi > target)) {
    std::ostringstream os;
    os << "F does not cross " << target << " for " << what << " in [" << lo << ", " << hi
       << "]: F = " << f_lo << " at " << lo << " and " << f_hi << " at " << hi;
    out.reason = os.str();
    return out;
  }
  const bool above_at_lo = f_lo > target;
  while (hi - lo > tolerance && out.iterations < 200) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    ++out.iterations;
    ((fos(mid) > target) == above_at_lo ? lo : hi) = mid;
  }
  out.exists = true;
  out.value = 0.5 * (lo + hi);
  out.factor_of_safety = fos(out.value);
  const double f_below = fos(lo), f_above = fos(hi);
  if (std::abs(f_below - f_above) > 1e-6 * target) {
    std::ostringstream os;
    os << "F jumps from " << f_below << " to " << f_above << " at " << what << " = " << out.value
       << " (the block lifts off or stops being driven there): no value gives F = " << target
       << " exactly, this is where F passes it";
    out.reason = os.str();
  }
  return out;
}

namespace detail {

inline void require_target(double target) { fdem::detail::require_positive("target_fos", target); }

/// The fill fraction in [0, 1] at which a falling F(fill) reaches `target`.
template <class Fos> lem_root fill_for_fos(const Fos& fos, double target, double tolerance) {
  require_target(target);
  fdem::detail::require_positive("tolerance", tolerance);
  const double dry = fos(0.0), full = fos(1.0);
  lem_root out;
  std::ostringstream os;
  if (dry <= target)
    os << "F = " << dry << " <= " << target << " already dry: no water level is needed";
  else if (full > target)
    os << "F = " << full << " > " << target << " with the water at its full level: no fill in "
       << "[0, 1] brings F to " << target;
  else
    return solve_for_fos(fos, 0.0, 1.0, target, "water.fill", tolerance);
  out.reason = os.str();
  return out;
}

/// The kh at which a falling F(kh) reaches `target`, on [0, kh_max] with kh_max the first of
/// 1, 2, 4, ... 1024 where F is at or below the target.
template <class Fos> lem_root yield_kh(const Fos& fos, double target, double tolerance) {
  require_target(target);
  fdem::detail::require_positive("tolerance", tolerance);
  lem_root out;
  std::ostringstream os;
  const double still = fos(0.0);
  if (still <= target) {
    os << "F = " << still << " <= " << target << " with kh = 0: the slope fails without an "
       << "earthquake, there is no yield acceleration";
    out.reason = os.str();
    return out;
  }
  double hi = 1.0;
  while (fos(hi) > target && hi < 1024.0)
    hi *= 2.0;
  if (fos(hi) > target) {
    os << "F = " << fos(hi) << " > " << target << " even at kh = " << hi;
    out.reason = os.str();
    return out;
  }
  return solve_for_fos(fos, 0.0, hi, target, "seismic.kh", tolerance);
}

/// The force in [0, hi] at which a rising F(force) reaches `target`, hi the first of `scale`
/// times 1, 2, 4, ... 2^20 where F reaches it; 0 (with a reason) when F(0) already does.
template <class Fos>
lem_root force_for_fos(const Fos& fos, double scale, double target, double relative_tolerance,
                       const char* what) {
  require_target(target);
  fdem::detail::require_positive("relative_tolerance", relative_tolerance);
  lem_root out;
  std::ostringstream os;
  const double bare = fos(0.0);
  if (bare >= target) {
    os << "F = " << bare << " >= " << target << " without an anchor";
    out.exists = true;
    out.factor_of_safety = bare;
    out.reason = os.str();
    return out;
  }
  const double start = std::max(scale, 1.0);
  double hi = start;
  while (fos(hi) < target && hi < start * 1048576.0)
    hi *= 2.0;
  if (fos(hi) < target) {
    os << "F = " << fos(hi) << " < " << target << " even with " << what << " = " << hi
       << " at this anchor's angle";
    out.reason = os.str();
    return out;
  }
  return solve_for_fos(fos, 0.0, hi, target, what, relative_tolerance * hi);
}

} // namespace detail
} // namespace fdem::lem
