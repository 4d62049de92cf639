// The contact law as a bundle of slots (normal, shear, strength, contact damping), each a type,
// called in a fixed order at each lump point. A slot the scene does not use is an empty type
// whose hooks compile to nothing (LIGGGHTS-style), so a scene pays only for what it asks for.
// Each slot's traits (point_context.hpp) say whether the kernel's SIMD lanes can run it and
// whether it needs the lump point's context (position, pore pressure).
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/law/point_context.hpp"
#include "fdem/law/point_state.hpp"

#include <cmath>
#include <cstdint>

namespace fdem {

/// Normal slot: Fn = -kn S dun (positive = compression), Eq. 3.
struct linear_normal {
  static constexpr bool lanes = true;
  template <class T> static T force(const material_coeffs<T>& m, T area, T dun) {
    return -m.kn * area * dun;
  }
};

/// Shear slot: incremental, Fs <- Fs - ks S d(dus); the increment is the relative shear
/// velocity times dt, exactly dus_now - dus_prev for the central-difference update.
struct incremental_shear {
  static constexpr bool lanes = true;
  template <int NS, class T>
  static void update(const material_coeffs<T>& m, T area, const T* dvs, T dt, T* fs) {
    const T k = m.ks * area * dt;
    for (int s = 0; s < NS; ++s)
      fs[s] -= k * dvs[s];
  }
};

/// Strength slot: none. Linear elastic springs that never fail (tests, elastic studies).
struct elastic {
  static constexpr bool can_fail = false;
  static constexpr bool lanes = true;
  template <int NS, class T>
  static void apply(const material_coeffs<T>&, T, T, T&, T*, std::uint8_t&) {}
};

/// Residual policy: keep cohesion after slip (perfectly plastic, the paper's Eq. 5).
struct keep_cohesion {
  static constexpr bool drops = false;
};
/// Residual policy: a point that slips loses cohesion and tensile strength (brittle).
struct drop_cohesion {
  static constexpr bool drops = true;
};

/// Strength slot: Mohr-Coulomb with tension cut-off and bond breakage (Eqs. 4-5).
template <class Residual = keep_cohesion> struct mohr_coulomb {
  static constexpr bool can_fail = true;
  static constexpr bool lanes = true;
  using residual = Residual;
  template <int NS, class T>
  static void apply(const material_coeffs<T>& m, T area, T dun, T& fn, T* fs, std::uint8_t& flags) {
    T cohesion = m.cohesion;
    if (flags & point_broken) {
      cohesion = T(0);
      if (dun > T(0)) { // open: a broken point carries nothing
        fn = T(0);
        for (int s = 0; s < NS; ++s)
          fs[s] = T(0);
        flags = static_cast<std::uint8_t>(flags & ~point_slipping);
        return;
      }
    } else if (-fn > m.tensile * area) { // Eq. 4: detach, strength gone for good
      flags = point_broken;
      fn = T(0);
      for (int s = 0; s < NS; ++s)
        fs[s] = T(0);
      return;
    }
    // Eq. 5; a bonded point in tension keeps c S + Fn tan phi (>= 0).
    T fmax = fn * m.tan_phi + cohesion * area;
    if (fmax < T(0)) fmax = T(0);
    T mag2 = T(0);
    for (int s = 0; s < NS; ++s)
      mag2 += fs[s] * fs[s];
    const T fmax2 = fmax * fmax;
    if (mag2 > fmax2) {
      const T scale = fmax / std::sqrt(mag2);
      for (int s = 0; s < NS; ++s)
        fs[s] *= scale;
      flags =
          static_cast<std::uint8_t>(flags | point_slipping | (Residual::drops ? point_broken : 0));
    } else if (mag2 > T(0) && mag2 >= fmax2 * T(1 - 1e-9)) {
      flags = static_cast<std::uint8_t>(flags | point_slipping); // still at the limit
    } else {
      flags = static_cast<std::uint8_t>(flags & ~point_slipping);
    }
  }
};

/// Contact damping slot: none.
struct no_contact_damping {
  static constexpr bool active = false;
  static constexpr bool lanes = true;
  void validate() const {}
  template <int NS, class T>
  void add(const material_coeffs<T>&, T, T, T, const T*, std::uint8_t, T&, T*) const {}
};

/// Contact damping slot: stiffness-proportional dashpots (Eq. 1's c_k), c = beta k S on the
/// relative velocity, normal and shear, while the point is closed or bonded. Not part of the
/// stored shear force, so it never counts toward the Coulomb limit.
struct contact_dashpot {
  static constexpr bool active = true;
  static constexpr bool lanes = true;
  double beta = 1e-4; ///< [s]: dashpot coefficient over spring stiffness
  /// A negative beta would feed energy in; NaN would poison every force.
  void validate() const { detail::require_non_negative("contact_dashpot.beta [s]", beta); }
  template <int NS, class T>
  void add(const material_coeffs<T>& m, T area, T dun, T dvn, const T* dvs, std::uint8_t flags,
           T& fn, T* fs) const {
    if ((flags & point_broken) && dun > T(0)) return;
    const T b = static_cast<T>(beta) * area;
    fn -= b * m.kn * dvn;
    for (int s = 0; s < NS; ++s)
      fs[s] -= b * m.ks * dvs[s];
  }
};

/// A contact law: the slots, called in order normal, shear, strength, damping. A slot with
/// `needs_context` gets the lump point's lump_point_context as its last argument (then so must the
/// law's caller); the law runs in the kernel's SIMD lanes only when every slot says `lanes` and
/// none needs the context.
template <class Strength = mohr_coulomb<keep_cohesion>, class Damping = no_contact_damping,
          class Normal = linear_normal, class Shear = incremental_shear>
struct contact_law {
  using strength_type = Strength;
  using damping_type = Damping;
  using normal_type = Normal;
  using shear_type = Shear;
  Damping damping{};

  /// Whether a slot asks for the point's context (the kernel then builds one per point).
  static constexpr bool needs_context =
      needs_point_context<Normal>::value || needs_point_context<Shear>::value ||
      needs_point_context<Strength>::value || needs_point_context<Damping>::value;
  /// Whether the kernel's fast path and SIMD lanes evaluate this law (the slots' own traits).
  static constexpr bool lanes = !needs_context && runs_in_lanes<Normal>::value &&
                                runs_in_lanes<Shear>::value && runs_in_lanes<Strength>::value &&
                                runs_in_lanes<Damping>::value;

  /// Throws invalid_parameter for a bad slot parameter (the stepper calls it before stepping).
  void validate() const { damping.validate(); }

  /// Evaluates one lump point: updates its stored shear force and flags, returns the forces on
  /// block j in the patch frame (normal, then shear components) including contact damping.
  /// `ctx` is the point's lump_point_context, given when (and only needed when) needs_context.
  template <int NS, class T, class... Ctx>
  void operator()(const material_coeffs<T>& m, T area, T dun, T dvn, const T* dvs, T dt, T* fs,
                  std::uint8_t& flags, T& fn_out, T* fs_out, const Ctx&... ctx) const {
    static_assert(sizeof...(Ctx) <= 1, "at most one lump_point_context");
    static_assert(!needs_context || sizeof...(Ctx) == 1,
                  "this law's slots need a lump_point_context");
    T fn;
    if constexpr (needs_point_context<Normal>::value)
      fn = Normal::force(m, area, dun, ctx...);
    else
      fn = Normal::force(m, area, dun);
    if constexpr (needs_point_context<Shear>::value)
      Shear::template update<NS>(m, area, dvs, dt, fs, ctx...);
    else
      Shear::template update<NS>(m, area, dvs, dt, fs);
    if constexpr (needs_point_context<Strength>::value)
      Strength::template apply<NS>(m, area, dun, fn, fs, flags, ctx...);
    else
      Strength::template apply<NS>(m, area, dun, fn, fs, flags);
    fn_out = fn;
    for (int s = 0; s < NS; ++s)
      fs_out[s] = fs[s];
    if constexpr (Damping::active) {
      if constexpr (needs_point_context<Damping>::value)
        damping.template add<NS>(m, area, dun, dvn, dvs, flags, fn_out, fs_out, ctx...);
      else
        damping.template add<NS>(m, area, dun, dvn, dvs, flags, fn_out, fs_out);
    }
  }
};

/// The paper's joint: Mohr-Coulomb with tension cut-off, cohesion kept (Eqs. 3-5).
using mohr_coulomb_law = contact_law<mohr_coulomb<keep_cohesion>>;
/// Brittle variant: cohesion and tension lost at first slip.
using brittle_mohr_coulomb_law = contact_law<mohr_coulomb<drop_cohesion>>;
/// Linear elastic springs, no failure.
using linear_elastic_law = contact_law<elastic>;

} // namespace fdem
