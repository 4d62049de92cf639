// The unexcavated state: how a model is brought to equilibrium under its own weight before the
// first cut (the joints elastic first and then given their strength, as UDEC and 3DEC do; gravity
// ramped in; or gravity at once), and what that start state has broken and slipping, per set.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/integrate/relax.hpp"
#include "fdem/law/point_state.hpp"
#include "fdem/rockmass/material.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

namespace fdem {

/// How stage 0 (the unexcavated model under gravity) is relaxed (docs/MODEL_CHOICES.md).
struct initial_state {
  enum method_type {
    /// Relax with every joint elastic (strengths out of reach), then give the joints their
    /// strength keeping the forces and displacements, and relax again: points in static tension
    /// break and points past the Coulomb limit slip, nothing else (UDEC/3DEC practice).
    elastic_first,
    /// Gravity rises linearly from 0 over `ramp_steps` steps, then the model is relaxed.
    ramped,
    /// Full gravity at once on the unstressed model (the mass drops and rebounds: a joint of
    /// little tensile strength tears in the first rebound).
    sudden
  };
  method_type method = elastic_first;
  long ramp_steps = 5000; ///< `ramped`: steps over which gravity rises to its full value

  void validate() const {
    detail::require(method == elastic_first || method == ramped || method == sudden,
                    "initial_state.method", static_cast<int>(method),
                    "must be elastic_first, ramped or sudden");
    detail::require(ramp_steps > 0 && ramp_steps <= 1000000000L, "initial_state.ramp_steps",
                    ramp_steps, "must be in [1, 1e9]");
  }
};

/// The method's name as scene files spell it.
inline const char* to_string(initial_state::method_type m) {
  switch (m) {
  case initial_state::ramped:
    return "ramped";
  case initial_state::sudden:
    return "sudden";
  default:
    return "elastic_first";
  }
}

/// The lump points of one material (joint set) in the active contacts and how many of them are
/// broken or slipping (a point can be both: a broken point in compression slides on friction).
struct set_point_state {
  int material = 0;
  std::string name;
  int points = 0;   ///< lump points with a share of area
  int broken = 0;   ///< bond lost (point_broken)
  int slipping = 0; ///< at the Coulomb limit (point_slipping)
  double broken_fraction() const { return points > 0 ? double(broken) / points : 0.0; }
  double slipping_fraction() const { return points > 0 ? double(slipping) / points : 0.0; }
};

/// The broken and slipping lump points of each material of `m`, by material index.
template <class Model> std::vector<set_point_state> point_states_by_set(const Model& m) {
  std::vector<set_point_state> out(m.materials().size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].material = static_cast<int>(k);
    out[k].name = m.materials()[k].name;
  }
  for (int c : m.active_contacts()) {
    auto& s = out[static_cast<std::size_t>(m.contact_material(c))];
    for (int k = 0; k < Model::space::points; ++k) {
      if (!(m.point_area(c, k) > 0)) continue;
      const std::uint8_t f = m.point_flags(c, k);
      ++s.points;
      if (f & point_broken) ++s.broken;
      if (f & point_slipping) ++s.slipping;
    }
  }
  return out;
}

namespace detail {
/// A joint no load of a rock slope reaches: cohesion and tensile strength of 1e30 Pa (finite, so
/// the contact loop's arithmetic stays finite in float as in double).
inline joint_material out_of_reach(joint_material m) {
  m.cohesion = 1e30;
  m.tensile_strength = 1e30;
  return m;
}

/// Puts a model's materials (or its gravity) back when it goes out of scope, also on an
/// exception: an interrupted start leaves no elastic joint and no partial gravity behind.
template <class Model> class start_guard {
public:
  explicit start_guard(Model& m) : m_(m), materials_(m.materials()), gravity_(m.gravity()) {}
  ~start_guard() {
    for (std::size_t k = 0; k < materials_.size(); ++k)
      if (m_.materials()[k].cohesion != materials_[k].cohesion ||
          m_.materials()[k].tensile_strength != materials_[k].tensile_strength)
        m_.set_material(static_cast<int>(k), materials_[k]);
    if (m_.gravity() != gravity_) m_.set_gravity(gravity_);
  }
  start_guard(const start_guard&) = delete;
  start_guard& operator=(const start_guard&) = delete;
  const std::vector<joint_material>& materials() const { return materials_; }
  const Eigen::Vector3d& gravity() const { return gravity_; }

private:
  Model& m_;
  std::vector<joint_material> materials_;
  Eigen::Vector3d gravity_;
};
} // namespace detail

/// Relaxes the unexcavated model `m` (at rest, unstressed, its stage begun) under its gravity by
/// `start`'s method. The result is the final relaxation's, with the steps and wall time of every
/// phase; an `elastic_first` whose elastic phase is not stable returns that phase, its reason
/// saying so. The model ends with its own materials and gravity, also on an exception.
template <class Stepper, class Model>
relax_result relax_initial_state(Stepper& stepper, Model& m, const relax_options& opt,
                                 const initial_state& start = {}) {
  start.validate();
  opt.validate();
  const auto t0 = std::chrono::steady_clock::now();
  detail::start_guard<Model> guard(m);
  long before = 0;
  if (start.method == initial_state::elastic_first) {
    for (std::size_t k = 0; k < guard.materials().size(); ++k)
      m.set_material(static_cast<int>(k), detail::out_of_reach(guard.materials()[k]));
    relax_result elastic = relax(stepper, m, opt);
    for (std::size_t k = 0; k < guard.materials().size(); ++k)
      m.set_material(static_cast<int>(k), guard.materials()[k]);
    if (elastic.verdict != verdict::stable) {
      elastic.reason = "with the joints elastic: " + elastic.reason;
      return elastic;
    }
    before = elastic.steps;
  } else if (start.method == initial_state::ramped) {
    const double dt = choose_time_step(m, opt);
    const Eigen::Vector3d g = guard.gravity();
    stepper.reset();
    // Gravity rises once per check interval: the ramp is linear to that granularity.
    const long chunk = std::max<long>(1, std::min<long>(opt.check_interval, start.ramp_steps));
    for (long done = 0; done < start.ramp_steps;) {
      const long n = std::min(chunk, start.ramp_steps - done);
      done += n;
      m.set_gravity(g * (static_cast<double>(done) / static_cast<double>(start.ramp_steps)));
      stepper.do_steps(m, dt, n);
    }
    m.set_gravity(g);
    before = start.ramp_steps;
  }
  relax_result r = relax(stepper, m, opt);
  r.steps += before;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

} // namespace fdem
