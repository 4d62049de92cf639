// Adaptive dynamic relaxation (Underwood's method): mass-proportional viscous damping whose
// coefficient follows the model's lowest frequency. The fastest approach to a static state under
// damping c m v is critical damping of the lowest mode, c = 2 omega_min; omega_min moves with the
// model (each excavation stage, each slipping joint), so a fixed c is right for one model only.
// The stepper estimates omega_min^2 by the Rayleigh quotient du.K du / du.M du of the recent
// steps, with K du = -(the change of the blocks' unbalanced forces) (the stepper's part: see
// dynamic_relaxation.hpp), and hands it to observe() every `refresh_steps` steps.
#pragma once

#include "fdem/damping/damping_policy.hpp"
#include "fdem/detail/require.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fdem {

/// Viscous mass-proportional damping c = 2 ratio omega_min, omega_min from a Rayleigh-quotient
/// estimate over the last `refresh_steps` steps, clamped to [min_coefficient, max_coefficient].
struct adaptive_damping {
  static constexpr bool kinetic = false;
  static constexpr bool adaptive = true;
  static constexpr bool velocity_proportional = true; ///< viscous: a slide reaches a terminal speed
  static constexpr const char* name = "adaptive";
  double ratio = 1.0;             ///< fraction of critical damping of the estimated mode
  int refresh_steps = 10;         ///< steps summed into one estimate
  double min_coefficient = 0.0;   ///< [1/s] lower clamp of c
  double max_coefficient = 1e3;   ///< [1/s] upper clamp of c (a stiff transient's estimate)
  double initial_coefficient = 0; ///< [1/s] c at the start of a stage, before an estimate

  void prepare(double dt) {
    detail::require(std::isfinite(ratio) && ratio > 0, "adaptive_damping.ratio", ratio,
                    "must be finite and > 0");
    detail::require(refresh_steps >= 1, "adaptive_damping.refresh_steps", refresh_steps,
                    "must be >= 1");
    detail::require_non_negative("adaptive_damping.min_coefficient [1/s]", min_coefficient);
    detail::require(std::isfinite(max_coefficient) && max_coefficient >= min_coefficient,
                    "adaptive_damping.max_coefficient [1/s]", max_coefficient,
                    "must be finite and >= min_coefficient");
    detail::require(std::isfinite(initial_coefficient) && initial_coefficient >= 0,
                    "adaptive_damping.initial_coefficient [1/s]", initial_coefficient,
                    "must be finite and >= 0");
    dt_ = dt;
    if (!started_) restart();
    viscous_.prepare(dt_);
  }
  /// Back to the initial coefficient (a new stage: the last stage's mode is not this one's).
  void restart() {
    started_ = true;
    viscous_.mass_coefficient = std::clamp(initial_coefficient, min_coefficient, max_coefficient);
    viscous_.prepare(dt_);
  }
  /// A new estimate from sum du.(-dF) (`stiffness`) and sum du.M du (`mass`) over the window.
  /// A window without motion, or with a softening response (a slip: du.K du <= 0), keeps the
  /// last coefficient.
  void observe(double stiffness, double mass) {
    if (!(mass > 0) || !(stiffness > 0) || !std::isfinite(stiffness / mass)) return;
    omega_ = std::sqrt(stiffness / mass);
    viscous_.mass_coefficient = std::clamp(2.0 * ratio * omega_, min_coefficient, max_coefficient);
    viscous_.prepare(dt_);
  }
  /// The coefficient in use [1/s] and the last frequency estimate [rad/s] (0 before one).
  double coefficient() const { return viscous_.mass_coefficient; }
  double omega_estimate() const { return omega_; }

  template <class T> T force(T f, T) const { return f; }
  template <class T> T velocity(T v, T dv) const { return viscous_.velocity(v, dv); }

private:
  double dt_ = 0.0, omega_ = 0.0;
  viscous_damping viscous_; ///< the damping in use
  bool started_ = false;    ///< whether restart() has set the initial coefficient
};

} // namespace fdem
