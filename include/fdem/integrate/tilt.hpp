// Tilting a table until its slope fails (Sect. 5, Fig. 14; docs/MODEL.md sect. 8): the table stays
// put in the model and gravity turns by beta about x, g = g (0, -sin beta, -cos beta), so the
// downhill direction is -y. The angle rises in steps from rest with the state carried, each step
// relaxed to a verdict; past the first failed step the march restarts from the last stable state
// at the resolution. The failure mode comes from what the blocks did in the failed step: each
// block stays, slides or rotates, and the mode is sliding, toppling or combined by moving mass.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/integrate/initial_state.hpp"
#include "fdem/integrate/relax.hpp"
#include "fdem/model/model.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace fdem {

/// Gravity on a table tilted by `beta` [rad] about x: its slope face (toward -y) goes downhill.
inline Eigen::Vector3d tilted_gravity(double beta, double g = 9.81) {
  return Eigen::Vector3d(0.0, -g * std::sin(beta), -g * std::cos(beta));
}

/// What one block did in the failed step.
enum class block_motion { stays, slides, rotates };
/// How the slope failed.
enum class failure_mode { none, sliding, toppling, combined };

inline const char* to_string(block_motion b) {
  return b == block_motion::stays ? "stays" : b == block_motion::slides ? "slides" : "rotates";
}
inline const char* to_string(failure_mode f) {
  switch (f) {
  case failure_mode::sliding:
    return "sliding";
  case failure_mode::toppling:
    return "toppling";
  case failure_mode::combined:
    return "combined";
  default:
    return "none";
  }
}

/// The tilt schedule and how motions are read.
struct tilt_options {
  double start = 0.0;                        ///< [rad] first angle relaxed (from rest)
  double coarse_step = 0.017453292519943295; ///< [rad] 1 deg
  double resolution = 0.0017453292519943296; ///< [rad] 0.1 deg: the refined march's step
  double max_angle = 1.0471975511965976;     ///< [rad] 60 deg: give up (no failure) past this
  relax_options relax;                       ///< verdict of each angle
  /// How the table, at rest and unstressed, first reaches equilibrium at the start angle (and
  /// the level table of the fresh trials); the later angles carry the state.
  initial_state initial{};
  double gravity = 9.81;  ///< [m/s^2]
  double table_top = 0.0; ///< [m] z of the table's top (lever arms)
  /// A moving block rotates when |d theta| times its top's height above the table exceeds this
  /// share of its centroid's displacement: a rigid turn about a point on the table gives >= 1,
  /// a slide ~0.
  double rotation_share = 0.5;
  /// Combined mode when sliding and rotating blocks each hold at least this share of the moving
  /// mass; otherwise the larger class names the mode.
  double combined_share = 0.1;

  void validate() const {
    detail::require(std::isfinite(start) && start >= 0 && start < 1.5707963267948966,
                    "tilt_options.start [rad]", start, "must be in [0, pi/2)");
    detail::require_positive("tilt_options.coarse_step [rad]", coarse_step);
    detail::require_positive("tilt_options.resolution [rad]", resolution);
    detail::require(resolution <= coarse_step, "tilt_options.resolution [rad]", resolution,
                    "must not exceed tilt_options.coarse_step");
    detail::require(std::isfinite(max_angle) && max_angle > start && max_angle < 1.5707963267948966,
                    "tilt_options.max_angle [rad]", max_angle, "must be in (start, pi/2)");
    detail::require_positive("tilt_options.gravity [m/s^2]", gravity);
    detail::require_finite("tilt_options.table_top [m]", table_top);
    detail::require_positive("tilt_options.rotation_share", rotation_share);
    detail::require(std::isfinite(combined_share) && combined_share > 0 && combined_share < 0.5,
                    "tilt_options.combined_share", combined_share, "must be in (0, 0.5)");
    initial.validate();
    relax.validate();
  }
};

/// One relaxed angle of the march.
struct tilt_stage {
  double beta; ///< [rad]
  relax_result relax;
};

/// What each block did between the last stable state and the end of a failed step.
struct tilt_kinematics {
  std::vector<block_motion> motion; ///< per block (fixed blocks stay)
  std::vector<double> translation;  ///< |du| of the centroid [m]
  std::vector<double> rotation;     ///< |d theta| [rad]
  double sliding_mass = 0, rotating_mass = 0;
  failure_mode mode = failure_mode::none;
};

/// The march's answer.
struct tilt_result {
  bool failed = false;
  double failure_angle = NAN; ///< [rad] first failed angle of the refined march
  double last_stable = NAN;   ///< [rad] the angle before it (bracket [last_stable, failure_angle])
  std::string reason;         ///< the failed step's relax reason, or why none failed
  tilt_kinematics kinematics; ///< of the failed step
  std::vector<tilt_stage> stages;
  /// After a failure by energy: the run on at the failure angle to the failure distance.
  relax_result developed;
  long steps = 0;
};

/// The saved state of a model (model::save()).
template <class Model> using state_of = model_state<typename Model::space, typename Model::scalar>;

namespace detail {

template <class Model> Eigen::VectorXd top_heights(const Model& m, double table_top) {
  Eigen::VectorXd h(m.num_blocks());
  for (int b = 0; b < m.num_blocks(); ++b)
    h(b) = std::max(shape_bounds(m.shape(b)).hi(Model::D - 1) - table_top, 1e-12);
  return h;
}

} // namespace detail

/// Classifies the motion of every block between `before` (a saved stable state) and now.
/// `moving_distance`: a block moves when its centroid or a corner (|d theta| times its top's
/// height) went further than this.
template <class Model>
tilt_kinematics classify_motion(const Model& m, const state_of<Model>& before,
                                double moving_distance, const tilt_options& opt) {
  tilt_kinematics k;
  const auto heights = detail::top_heights(m, opt.table_top);
  const int n = m.num_blocks();
  k.motion.assign(static_cast<std::size_t>(n), block_motion::stays);
  k.translation.assign(static_cast<std::size_t>(n), 0.0);
  k.rotation.assign(static_cast<std::size_t>(n), 0.0);
  for (int b : m.free_blocks()) {
    const auto q = static_cast<std::size_t>(b);
    double du2 = 0, dth2 = 0;
    for (int d = 0; d < Model::D; ++d)
      du2 += std::pow(m.displacement(b)(d) - static_cast<double>(before.kin[q].u[d]), 2);
    for (int r = 0; r < Model::R; ++r)
      dth2 += std::pow(m.rotation(b)(r) - static_cast<double>(before.kin[q].th[r]), 2);
    const double du = std::sqrt(du2), turn = std::sqrt(dth2) * heights(b);
    k.translation[q] = du;
    k.rotation[q] = std::sqrt(dth2);
    if (std::max(du, turn) <= moving_distance) continue;
    const bool rotates = turn > opt.rotation_share * du;
    k.motion[q] = rotates ? block_motion::rotates : block_motion::slides;
    (rotates ? k.rotating_mass : k.sliding_mass) += m.real_mass(b);
  }
  const double total = k.sliding_mass + k.rotating_mass;
  if (total > 0) {
    const double rot = k.rotating_mass / total;
    k.mode = rot >= opt.combined_share && rot <= 1 - opt.combined_share
                 ? failure_mode::combined
                 : (rot > 0.5 ? failure_mode::toppling : failure_mode::sliding);
  }
  return k;
}

/// Relaxes `m` at one angle from its current state; displacements count from here. `from_rest`:
/// the model is at rest and unstressed, and reaches equilibrium by `opt.initial`'s method.
template <class Stepper, class Model>
relax_result relax_at_angle(Stepper& stepper, Model& m, double beta, const tilt_options& opt,
                            bool from_rest = false) {
  m.set_gravity(tilted_gravity(beta, opt.gravity));
  m.begin_stage();
  return from_rest ? relax_initial_state(stepper, m, opt.relax, opt.initial)
                   : relax(stepper, m, opt.relax);
}

/// The failure distance relax() uses for `m` with `opt` (docs/MODEL.md: 10 % of the smallest
/// block).
template <class Model> double failure_distance_of(const Model& m, const relax_options& opt) {
  if (opt.failure_distance > 0) return opt.failure_distance;
  double d = HUGE_VAL;
  for (int b : m.free_blocks())
    d = std::min(d, 0.1 * m.min_dimension(b));
  return d;
}

/// A step that failed by energy (kinetic energy rising) before any block went far: runs on at
/// the same angle, without the energy criterion, until a block passes the failure distance (or
/// the budget is spent), so that the mechanism is developed when its kinematics are read. Ends
/// `stable` if the alarm was false.
template <class Stepper, class Model>
void develop(Stepper& stepper, Model& m, tilt_result& res, const tilt_options& opt) {
  res.developed = relax_result{};
  const auto& last = res.stages.back().relax;
  if (last.diverged || last.max_displacement >= failure_distance_of(m, opt.relax)) return;
  relax_options more = opt.relax;
  more.energy_windows = 0;
  res.developed = relax(stepper, m, more);
  res.steps += res.developed.steps;
}

/// Observer of the march that does nothing.
struct no_tilt_observer {
  template <class Model> void operator()(const tilt_stage&, const Model&) const {}
};

/// Tilts `m` from rest: relaxes at `opt.start`, raises beta by `coarse_step` with the state
/// carried until a step is not stable (failed, or undecided within the budget), then goes back
/// to the last stable state and marches at `resolution` to the first angle that is not stable.
/// The model is left in the state at the end of that step. `after(stage, model)` is called once
/// each angle is relaxed (before a failed coarse step is undone).
template <class Stepper, class Model, class After = no_tilt_observer>
tilt_result tilt_until_failure(Stepper& stepper, Model& m, const tilt_options& opt = {},
                               After&& after = After{}) {
  opt.validate();
  tilt_result res;
  const double moving = opt.relax.moving_fraction * failure_distance_of(m, opt.relax);
  auto run = [&](double beta, bool from_rest = false) {
    tilt_stage s{beta, relax_at_angle(stepper, m, beta, opt, from_rest)};
    res.steps += s.relax.steps;
    res.stages.push_back(s);
    after(static_cast<const tilt_stage&>(s), static_cast<const Model&>(m));
    return s.relax.verdict == verdict::stable;
  };
  if (!run(opt.start, true)) {
    res.failed = true;
    res.failure_angle = opt.start;
    res.reason = "not stable at the start angle: " + res.stages.back().relax.reason;
    return res;
  }
  double stable = opt.start;
  for (const double step : {opt.coarse_step, opt.resolution}) {
    // Angles by index from the last stable one, so that round-off does not pile up.
    for (int i = 1;; ++i) {
      const double beta = stable + i * step;
      if (beta > opt.max_angle + 1e-12) {
        res.reason = "stable up to tilt_options.max_angle";
        res.last_stable = beta - step;
        return res;
      }
      const auto before = m.save();
      if (run(beta)) continue;
      if (step == opt.resolution || opt.coarse_step == opt.resolution) {
        develop(stepper, m, res, opt);
        // An energy alarm that settles once run on was no failure: the march goes on.
        if (res.developed.verdict == verdict::stable) continue;
        res.failed = true;
        res.failure_angle = beta;
        res.last_stable = beta - step;
        res.reason = res.stages.back().relax.reason;
        res.kinematics = classify_motion(m, before, moving, opt);
        return res;
      }
      stable = beta - step;
      m.restore(before);
      break;
    }
  }
  return res;
}

/// A fresh trial: from a state at rest on the level table (`level`), gravity is turned to
/// `beta` at once and relaxed. No tilt history is carried.
template <class Stepper, class Model>
relax_result fresh_trial(Stepper& stepper, Model& m, const state_of<Model>& level, double beta,
                         const tilt_options& opt) {
  m.restore(level);
  return relax_at_angle(stepper, m, beta, opt);
}

/// A bisection of the failure angle from fresh trials in [lo, hi] (lo stable, hi not) to
/// `opt.resolution`; returns the bracket's upper end, NaN when the ends do not bracket it.
template <class Stepper, class Model>
double bisect_failure_angle(Stepper& stepper, Model& m, double lo, double hi,
                            const tilt_options& opt, long* steps = nullptr) {
  opt.validate();
  const auto r0 = relax_at_angle(stepper, m, 0.0, opt, true);
  detail::require(r0.verdict == verdict::stable, "level-table relaxation", to_string(r0.verdict),
                  "must be stable before the fresh trials");
  const auto level = m.save();
  long n = r0.steps;
  auto stable_at = [&](double beta) {
    const auto r = fresh_trial(stepper, m, level, beta, opt);
    n += r.steps;
    return r.verdict == verdict::stable;
  };
  double result = NAN;
  if (stable_at(lo) && !stable_at(hi)) {
    while (hi - lo > opt.resolution * (1 + 1e-9)) {
      const double mid = 0.5 * (lo + hi);
      (stable_at(mid) ? lo : hi) = mid;
    }
    result = hi;
  }
  if (steps) *steps = n;
  return result;
}

} // namespace fdem
