// The design answer: the smallest force (the capacity, and the pretension of an active anchor,
// of chosen elements, scaled together) for which strength reduction gives F >= a target, from
// one equilibrium state. F grows with the force: bracketing by doubling, then bisection, every
// trial a strength-reduction search on a copy of the model.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/model/model.hpp"
#include "fdem/stability/factor_of_safety.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace fdem {

/// Settings of a design search.
struct design_options {
  double target = 1.5;            ///< F to reach
  double tolerance = 0.02;        ///< stop at F in [target, target + tolerance]...
  double force_tolerance = 0.005; ///< ...or when the force bracket is this narrow (relative)
  int max_trials = 16;
  std::vector<int> elements; ///< the elements whose force is designed; empty = every element
  fos_options fos{};         ///< each trial's strength reduction (joints only, never the bolts)

  void validate() const {
    detail::require(std::isfinite(target) && target > 0, "design target F", target, "must be > 0");
    detail::require(std::isfinite(tolerance) && tolerance > 0, "design tolerance", tolerance,
                    "must be > 0");
    detail::require(std::isfinite(force_tolerance) && force_tolerance > 0, "design force_tolerance",
                    force_tolerance, "must be > 0");
    detail::require(max_trials >= 2 && max_trials <= 100, "design max_trials", max_trials,
                    "must be in [2, 100]");
    fos.validate();
  }
};

/// One trial: the scale of the elements' forces, the force of the first designed element [N]
/// and the strength reduction's answer.
struct design_trial {
  double scale = 0, force = 0;
  fos_result fos;
};

struct design_result {
  bool found = false;
  double scale = NAN; ///< of the elements' own capacities
  double force = NAN; ///< the first designed element's capacity at that scale [N]
  double fos = NAN;   ///< F reached there
  std::string reason;
  std::vector<design_trial> trials;
};

/// The smallest scale of the chosen elements' capacities (and pretensions) for which
/// factor_of_safety(state) >= target: the scene's own force first, doubled or halved to a
/// bracket, then bisected until F is within the tolerance above the target. `m` is untouched.
template <class Space, class T, class Stepper>
design_result smallest_reinforcement(const model<Space, T>& m, const Stepper& stepper,
                                     const model_state<Space, T>& state,
                                     const design_options& opt = {}) {
  opt.validate();
  std::vector<int> which = opt.elements;
  if (which.empty())
    for (int e = 0; e < m.num_reinforcement(); ++e)
      which.push_back(e);
  detail::require(!which.empty(), "design elements", 0,
                  "the model has no reinforcement element to design");
  for (int e : which)
    detail::require(e >= 0 && e < m.num_reinforcement(), "design element index", e,
                    "is out of range");
  design_result res;
  auto trial = [&](double k) {
    auto copy = m;
    copy.restore(state);
    for (int e : which)
      copy.scale_reinforcement(e, k);
    design_trial t;
    t.scale = k;
    t.force = copy.reinforcement(which.front()).axial_capacity;
    t.fos = factor_of_safety(copy, stepper, copy.save(), opt.fos);
    res.trials.push_back(t);
    return t.fos.found ? t.fos.fos : (t.fos.stable_factor >= opt.fos.max_factor ? HUGE_VAL : 0.0);
  };
  double lo = 0, hi = 0, f_hi = NAN;
  double k = 1, f = trial(k);
  if (f >= opt.target) {
    hi = k;
    f_hi = f;
    while (static_cast<int>(res.trials.size()) < opt.max_trials && lo == 0) {
      k *= 0.5;
      f = trial(k);
      if (f >= opt.target) {
        hi = k;
        f_hi = f;
      } else {
        lo = k;
      }
    }
  } else {
    lo = k;
    while (static_cast<int>(res.trials.size()) < opt.max_trials && hi == 0) {
      k *= 2;
      f = trial(k);
      if (f >= opt.target) {
        hi = k;
        f_hi = f;
      } else {
        lo = k;
      }
    }
  }
  if (hi == 0) {
    res.reason = "F stays below " + std::to_string(opt.target) + " up to " + std::to_string(k) +
                 " times the elements' force";
    return res;
  }
  while (static_cast<int>(res.trials.size()) < opt.max_trials &&
         f_hi > opt.target + opt.tolerance && hi - lo > opt.force_tolerance * hi) {
    const double mid = 0.5 * (lo + hi);
    const double fm = trial(mid);
    if (fm >= opt.target) {
      hi = mid;
      f_hi = fm;
    } else {
      lo = mid;
    }
  }
  res.found = true;
  res.scale = hi;
  res.fos = f_hi;
  res.force = m.reinforcement(which.front()).axial_capacity * hi;
  res.reason = f_hi <= opt.target + opt.tolerance
                   ? "F within the tolerance above the target"
                   : "the force bracket is narrower than the force tolerance";
  return res;
}

} // namespace fdem
