// The uncertain inputs of a jointed slope and their sampling: the joints' cohesion and friction
// angle (correlated through a Gaussian copula with coefficient rho between their normal scores),
// their tensile strength, and the plane offsets of chosen joint sets (uniform over one spacing).
// Realisation i under a seed always draws the same numbers (random.hpp), in a fixed order, so a
// study gives the same inputs on any number of ranks or threads, and adding realisations keeps
// the earlier ones.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/scene/resolve.hpp"
#include "fdem/scene/scene.hpp"
#include "fdem/scene/slope.hpp"
#include "fdem/stochastic/distribution.hpp"
#include "fdem/stochastic/random.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace fdem::stochastic {

/// What varies between realisations, and the seed of the study.
struct uncertainty {
  distribution cohesion = distribution::fixed(0.13e6);        ///< [Pa]
  distribution friction_angle = distribution::fixed(deg(30)); ///< [rad]
  double correlation = 0.0; ///< rho between the normal scores of cohesion and friction
  distribution tensile_strength = distribution::fixed(0.6e6); ///< [Pa]
  /// Which joint sets (by position) get the sampled strength; the others keep their material.
  std::vector<bool> sampled_sets{true};
  /// Which joint sets' (by position) planes move by a uniform fraction of their spacing.
  std::vector<bool> random_offsets{};
  std::uint64_t seed = 1;

  void validate() const {
    cohesion.validate("uncertainty.cohesion");
    friction_angle.validate("uncertainty.friction_angle");
    tensile_strength.validate("uncertainty.tensile_strength");
    fdem::detail::require(std::isfinite(correlation) && correlation > -1 && correlation < 1,
                          "uncertainty.correlation", correlation, "must be in (-1, 1)");
    fdem::detail::require(cohesion.support_lo() >= 0, "uncertainty.cohesion lowest value",
                          cohesion.support_lo(), "must be >= 0 Pa (truncate a normal at lo >= 0)");
    fdem::detail::require(
        tensile_strength.support_lo() >= 0, "uncertainty.tensile_strength lowest value",
        tensile_strength.support_lo(), "must be >= 0 Pa (truncate a normal at lo >= 0)");
    fdem::detail::require(friction_angle.support_lo() >= 0 && friction_angle.support_hi() < deg(90),
                          "uncertainty.friction_angle range [rad]", friction_angle.support_hi(),
                          "must lie in [0, 90) deg (truncate with lo and hi)");
  }
};

/// The inputs of one realisation.
struct realisation {
  std::uint64_t index = 0;
  double cohesion = 0.0;         ///< [Pa]
  double friction_angle = 0.0;   ///< [rad]
  double tensile_strength = 0.0; ///< [Pa]
  /// Shift of each set's planes normal to themselves, as a fraction of its spacing, in [0, 1)
  /// (0 for sets whose offset is not random); one entry per flag of random_offsets.
  std::vector<double> offset_shift;
  /// The shift of set k (0 beyond the flags).
  double shift(std::size_t k) const { return k < offset_shift.size() ? offset_shift[k] : 0.0; }
};

/// Realisation `index` of `u`. Draws 0 and 1 are the scores of cohesion and friction, 2 the
/// tensile strength's, 3 + k set k's offset, whichever inputs vary: switching one input on or off
/// leaves the others' values unchanged.
inline realisation sample(const uncertainty& u, std::uint64_t index) {
  realisation r;
  r.index = index;
  const double z1 = standard_normal(u.seed, index, 0);
  const double z2 = u.correlation * z1 + std::sqrt(1.0 - u.correlation * u.correlation) *
                                             standard_normal(u.seed, index, 1);
  r.cohesion = u.cohesion.from_score(z1);
  r.friction_angle = u.friction_angle.from_score(z2);
  r.tensile_strength = u.tensile_strength.quantile(uniform01(u.seed, index, 2));
  for (std::size_t k = 0; k < u.random_offsets.size(); ++k)
    r.offset_shift.push_back(u.random_offsets[k] ? uniform01(u.seed, index, 3 + k) : 0.0);
  return r;
}

namespace detail {

inline void require_sets(const uncertainty& u, std::size_t sets) {
  fdem::detail::require(u.sampled_sets.size() <= sets, "uncertainty.sampled_sets size",
                        u.sampled_sets.size(), "must not exceed the scene's number of joint sets");
  fdem::detail::require(u.random_offsets.size() <= sets, "uncertainty.random_offsets size",
                        u.random_offsets.size(),
                        "must not exceed the scene's number of joint sets");
}

inline bool flagged(const std::vector<bool>& flags, std::size_t k) {
  return k < flags.size() && flags[k];
}

inline void put_strength(joint_material& m, const realisation& r) {
  m.cohesion = r.cohesion;
  m.friction_angle = r.friction_angle;
  m.tensile_strength = r.tensile_strength;
}

} // namespace detail

/// `s` with the realisation's strength on the sampled sets and its planes shifted from their
/// positions in `s` (a NaN offset, a plane through the toe, shifts from there).
inline slope_scene apply(const slope_scene& s, const uncertainty& u, const realisation& r) {
  detail::require_sets(u, 3);
  slope_scene out = s;
  const auto sets = s.joint_sets();
  for (std::size_t k = 0; k < 3; ++k) {
    if (detail::flagged(u.sampled_sets, k)) detail::put_strength(out.materials[k], r);
    if (detail::flagged(u.random_offsets, k))
      out.offsets[k] = sets[k].offset + r.shift(k) * s.spacing[k];
  }
  return out;
}

/// The same for a general scene: its sets by position in `s.sets`.
inline scene apply(const scene& s, const uncertainty& u, const realisation& r) {
  detail::require_sets(u, s.sets.size());
  scene out = s;
  const auto sets = scene_joint_sets(s);
  for (std::size_t k = 0; k < s.sets.size(); ++k) {
    if (detail::flagged(u.sampled_sets, k)) detail::put_strength(out.sets[k].material, r);
    if (detail::flagged(u.random_offsets, k))
      out.sets[k].offset = sets[k].offset + r.shift(k) * s.sets[k].spacing;
  }
  return out;
}

} // namespace fdem::stochastic
