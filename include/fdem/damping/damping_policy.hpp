// Damping policies for dynamic relaxation (docs/MODEL.md sect. 5): none, viscous mass-proportional
// (Eqs. 1-2, with the contact part in the contact law's dashpot slot), Cundall's local
// non-viscous damping, and kinetic damping. Each acts per degree of freedom in the integrator.
#pragma once

#include "fdem/detail/require.hpp"

#include <cmath>
#include <type_traits>

namespace fdem {

/// No damping: energy-conserving dynamics.
struct no_damping {
  static constexpr bool kinetic = false;
  static constexpr const char* name = "none";
  void prepare(double) {}
  template <class T> T force(T f, T) const { return f; }
  template <class T> T velocity(T v, T dv) const { return v + dv; }
};

/// Mass-proportional viscous damping, force -c m v (and -c I w), integrated semi-implicitly so
/// that any c >= 0 is stable. `mass_coefficient` c is in 1/s (c_m / m of Eq. 1).
struct viscous_damping {
  static constexpr bool kinetic = false;
  static constexpr bool velocity_proportional = true; ///< a slide reaches a terminal speed
  static constexpr const char* name = "viscous";
  double mass_coefficient = 0.0;
  void prepare(double dt) {
    detail::require_non_negative("viscous_damping.mass_coefficient [1/s]", mass_coefficient);
    half_ = 0.5 * mass_coefficient * dt;
  }
  template <class T> T force(T f, T) const { return f; }
  template <class T> T velocity(T v, T dv) const {
    return static_cast<T>(((1.0 - half_) * v + dv) / (1.0 + half_));
  }
  /// The coefficient that damps a mode of angular frequency `omega` at `ratio` of critical.
  static viscous_damping for_mode(double omega, double ratio = 1.0) {
    viscous_damping v;
    v.mass_coefficient = 2.0 * ratio * omega;
    return v;
  }

private:
  double half_ = 0.0;
};

/// Cundall's local non-viscous damping: each DOF's force is reduced by alpha |F| sign(v).
struct local_damping {
  static constexpr bool kinetic = false;
  static constexpr const char* name = "local";
  double alpha = 0.8;
  void prepare(double) {
    detail::require(std::isfinite(alpha) && alpha >= 0 && alpha < 1, "local_damping.alpha", alpha,
                    "must be in [0, 1)");
  }
  template <class T> T force(T f, T v) const {
    const T a = static_cast<T>(alpha) * std::abs(f);
    return v > T(0) ? f - a : (v < T(0) ? f + a : f);
  }
  template <class T> T velocity(T v, T dv) const { return v + dv; }
};

/// Kinetic damping: undamped steps, all velocities zeroed at each peak of the kinetic energy.
struct kinetic_damping {
  static constexpr bool kinetic = true;
  static constexpr const char* name = "kinetic";
  void prepare(double) {}
  template <class T> T force(T f, T) const { return f; }
  template <class T> T velocity(T v, T dv) const { return v + dv; }
};

namespace detail {
/// Whether a damping policy resists motion in proportion to its speed (D::velocity_proportional):
/// a slide under it settles at a terminal speed instead of accelerating, so relax() cannot wait
/// for the kinetic energy to rise (see relax_options::energy_windows).
template <class D, class = void> struct is_velocity_proportional : std::false_type {};
template <class D>
struct is_velocity_proportional<D, std::void_t<decltype(D::velocity_proportional)>>
    : std::bool_constant<D::velocity_proportional> {};
} // namespace detail

} // namespace fdem
