// relax(): drive a stepper until the model is in equilibrium, has failed, or the step budget is
// spent (docs/MODEL.md sect. 5), and say which, with the moving blocks and the slipping lump
// points.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/integrate/dynamic_relaxation.hpp"
#include "fdem/integrate/observers.hpp"
#include "fdem/model/model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace fdem {

enum class verdict { stable, failed, undecided };

inline const char* to_string(verdict v) {
  switch (v) {
  case verdict::stable:
    return "stable";
  case verdict::failed:
    return "failed";
  default:
    return "undecided";
  }
}

/// Convergence and failure criteria of a relaxation.
struct relax_options {
  double tolerance = 1e-5; ///< stable when the unbalanced-force ratio stays below this
  /// Stable also needs the kinetic ratio (the force that each block's motion stands for, see
  /// relax_result::kinetic_ratio) below this; 0 = `tolerance`. A block sliding at a steady speed
  /// is in force balance (friction equals the drive) but not at rest: without this a slide with
  /// a driving imbalance below `tolerance` would be called stable.
  double kinetic_tolerance = 0.0;
  long max_steps = 200000; ///< step budget of this relaxation
  int check_interval = 20; ///< steps between convergence checks (and observer calls)
  int confirmations = 2;   ///< consecutive checks below tolerance needed for `stable`
  /// Failure distance [m]: a block that moves more than this since the stage began means
  /// failure. 0 = 10 % of the smallest block dimension (docs/MODEL.md).
  double failure_distance = 0.0;
  double time_step = 0.0;        ///< [s]; 0 = the stable step times `time_step_factor`
  double time_step_factor = 0.8; ///< f in dt = f 2 / omega_max
  /// Failure by energy: kinetic energy rising over this many consecutive windows while the
  /// ratio stays above 1000 tolerance. Under velocity-proportional damping (viscous, adaptive)
  /// a slide settles at a terminal speed and its energy stops rising, so there the same count
  /// of windows also ends a stage as a sustained slide: out of balance, and the displacement
  /// gained window by window, extrapolated to the step budget, passes the failure distance
  /// (see detail::projected_displacement). There too, a creep that at its pace neither passes
  /// the failure distance nor comes to rest within the budget ends the stage undecided, as the
  /// budget would (see detail::windows_to_rest). 0 disables all three.
  int energy_windows = 4;
  long energy_window_steps = 2000; ///< steps per energy window
  double reference_force = 0.0;    ///< [N]; 0 = the mean weight of the free blocks
  double moving_fraction = 0.1;    ///< a block is "moving" past this fraction of failure_distance

  void validate() const {
    detail::require_positive("relax_options.tolerance", tolerance);
    detail::require_non_negative("relax_options.kinetic_tolerance", kinetic_tolerance);
    detail::require(max_steps > 0, "relax_options.max_steps", max_steps, "must be > 0");
    detail::require(check_interval > 0, "relax_options.check_interval", check_interval,
                    "must be > 0");
    detail::require(confirmations > 0, "relax_options.confirmations", confirmations, "must be > 0");
    detail::require_non_negative("relax_options.failure_distance [m]", failure_distance);
    detail::require_non_negative("relax_options.time_step [s]", time_step);
    detail::require(std::isfinite(time_step_factor) && time_step_factor > 0 &&
                        time_step_factor <= 1,
                    "relax_options.time_step_factor", time_step_factor, "must be in (0, 1]");
    detail::require_non_negative("relax_options.reference_force [N]", reference_force);
    detail::require(energy_windows >= 0, "relax_options.energy_windows", energy_windows,
                    "must be >= 0 (0 disables the energy criterion)");
    detail::require(energy_windows == 0 || energy_window_steps > 0,
                    "relax_options.energy_window_steps", energy_window_steps,
                    "must be > 0 while the energy criterion is on");
    detail::require_non_negative("relax_options.moving_fraction", moving_fraction);
  }
};

/// What a relaxation found.
struct relax_result {
  fdem::verdict verdict = verdict::undecided;
  std::string reason; ///< why the verdict (criterion met, or budget spent)
  long steps = 0;
  double dt = 0.0;
  double ratio = 0.0; ///< last unbalanced-force ratio
  /// Last kinetic ratio: max over free blocks of omega_b sqrt(2 m_b KE_b) / reference force,
  /// the force amplitude of an elastic oscillation with the block's kinetic energy (omega_b the
  /// block's frequency bound, real mass; independent of density scaling). It decays with the
  /// unbalanced-force ratio as a model settles, and stays up while a block keeps moving.
  double kinetic_ratio = 0.0;
  double kinetic_energy = 0.0;
  double max_displacement = 0.0; ///< since the stage began [m]
  double wall_seconds = 0.0;
  bool diverged = false; ///< a non-finite value appeared (never silently continued)
  std::vector<int> moving_blocks;
  std::vector<point_ref> slipping_points;
};

namespace detail {
/// The largest block displacement a relaxation will have reached when `windows_left` more
/// windows are done, from `now` and the gains of its last two windows. A gain ratio r < 1 is a
/// creep slowing down geometrically (it adds gain (r + r^2 + ... + r^n)); r >= 1 a slide at
/// least as fast as before, taken at its last gain per window (a lower bound if it
/// accelerates). Without two gains to compare, nothing is extrapolated.
inline double projected_displacement(double now, double gain, double last_gain, long windows_left) {
  if (!(gain > 0) || !(last_gain > 0) || windows_left <= 0) return now;
  const double r = gain / last_gain, n = static_cast<double>(windows_left);
  if (r >= 1) return now + gain * n;
  return now + gain * r * (1 - std::pow(r, n)) / (1 - r);
}

/// The windows a creep needs to come to rest, i.e. to bring its ratios down by `excess` (the
/// largest of ratio / tolerance), if its pace keeps falling by the ratio of its last two
/// window gains (the speed, and with it the kinetic ratio, goes as the gain per window);
/// infinite for a pace that does not fall, 0 when already at rest.
inline double windows_to_rest(double excess, double gain, double last_gain) {
  if (!(excess > 1)) return 0.0;
  if (!(gain > 0) || !(last_gain > 0)) return 0.0; // no pace to extrapolate
  const double r = gain / last_gain;
  if (r >= 1) return std::numeric_limits<double>::infinity();
  return std::log(excess) / -std::log(r);
}

/// Whether the stepper's damping lets a slide settle at a terminal speed.
template <class Stepper, class = void> struct slides_at_terminal_speed : std::false_type {};
template <class Stepper>
struct slides_at_terminal_speed<Stepper, std::void_t<typename Stepper::damping_type>>
    : is_velocity_proportional<typename Stepper::damping_type> {};
} // namespace detail

/// The time step relax() will use: the requested one if it is within the stable limit
/// (refused with the limit named otherwise), else f times the limit.
template <class Model> double choose_time_step(const Model& m, const relax_options& opt) {
  const double limit = m.stable_time_step(1.0);
  if (opt.time_step > 0) {
    if (opt.time_step > limit) {
      std::ostringstream why; // the limit at full precision: to_string would print 0.000012
      why.precision(17);
      why << "exceeds the stable limit 2/omega_max = " << limit
          << " s; use a smaller step or density scaling";
      detail::require(false, "relax_options.time_step [s]", opt.time_step, why.str().c_str());
    }
    return opt.time_step;
  }
  if (!std::isfinite(limit)) return 1e-3; // no springs at all: free flight, any step is exact
  return opt.time_step_factor * limit;
}

/// Relaxes `m` with `stepper` until stable, failed or the budget is spent; `obs(model,
/// observation)` is called at each check. Displacements count from the last begin_stage().
template <class Stepper, class Model, class Observer = null_observer>
relax_result relax(Stepper& stepper, Model& m, const relax_options& opt = {},
                   Observer&& obs = Observer{}) {
  opt.validate();
  const auto t0 = std::chrono::steady_clock::now();
  relax_result res;
  res.dt = choose_time_step(m, opt);
  double fail_dist = opt.failure_distance;
  if (fail_dist == 0.0) {
    fail_dist = std::numeric_limits<double>::infinity();
    for (int b : m.free_blocks())
      fail_dist = std::min(fail_dist, 0.1 * m.min_dimension(b));
  }
  if (m.num_free_blocks() == 0) {
    res.verdict = verdict::stable;
    res.reason = "no free block";
    return res;
  }
  const double ref = opt.reference_force > 0 ? opt.reference_force : m.mean_free_weight();
  detail::require(ref > 0, "unbalanced-force reference [N]", ref,
                  "is zero (no gravity on the free blocks): set relax_options.reference_force");
  // Moments count as forces at the block's radius of gyration.
  std::vector<double> inv_gyration2, kinetic_weight;
  for (int b : m.free_blocks()) {
    const double L = std::max(0.5 * m.min_dimension(b), 1e-12);
    inv_gyration2.push_back(1.0 / (L * L));
    kinetic_weight.push_back(2.0 * m.omega_squared_bound(b) * m.real_mass(b));
  }
  const double kinetic_tol = opt.kinetic_tolerance > 0 ? opt.kinetic_tolerance : opt.tolerance;
  stepper.reset();
  int below = 0, rises = 0, slides = 0, creeps = 0;
  double window_ke = -1.0, window_displacement = 0.0, last_gain = 0.0;
  long next_window = opt.energy_window_steps;
  long steps = 0;
  while (steps < opt.max_steps) {
    const long n = std::min<long>(opt.check_interval, opt.max_steps - steps);
    stepper.do_steps(m, res.dt, n, no_hook{}, true);
    steps += n;
    const auto& dg = stepper.diagnostics();
    double worst = 0.0, ke = 0.0, dmax = 0.0, kin2 = 0.0;
    const auto& fb = m.free_blocks();
    for (std::size_t q = 0; q < fb.size(); ++q) {
      const std::size_t b = static_cast<std::size_t>(fb[q]);
      worst = std::max({worst, dg[3 * b], dg[3 * b + 1] * inv_gyration2[q]});
      ke += dg[3 * b + 2];
      kin2 = std::max(kin2, kinetic_weight[q] * dg[3 * b + 2]);
      dmax = std::max(dmax, m.stage_displacement(fb[q]).squaredNorm());
    }
    res.ratio = std::sqrt(worst) / ref;
    res.kinetic_ratio = std::sqrt(kin2) / ref;
    res.kinetic_energy = ke;
    res.max_displacement = std::sqrt(dmax);
    res.steps = steps;
    if (!std::isfinite(res.ratio) || !std::isfinite(res.kinetic_ratio) || !std::isfinite(ke) ||
        !std::isfinite(res.max_displacement)) {
      res.verdict = verdict::failed;
      res.diverged = true;
      res.reason = "diverged: a non-finite force or displacement appeared";
      break;
    }
    if constexpr (!is_null_observer<std::decay_t<Observer>>::value)
      obs(static_cast<const Model&>(m),
          observation{steps, m.time(), res.ratio, ke, res.max_displacement});
    if (res.max_displacement > fail_dist) {
      res.verdict = verdict::failed;
      res.reason =
          "a block moved more than the failure distance " + std::to_string(fail_dist) + " m";
      break;
    }
    below = res.ratio < opt.tolerance && res.kinetic_ratio < kinetic_tol ? below + 1 : 0;
    if (below >= opt.confirmations) {
      res.verdict = verdict::stable;
      res.reason = "unbalanced-force and kinetic ratios below tolerance";
      break;
    }
    if (opt.energy_windows > 0 && steps >= next_window) {
      next_window += opt.energy_window_steps;
      // Out of balance: by force, or by motion (a slide whose drive is below the tolerance).
      const bool out_of_balance = std::max(res.ratio, res.kinetic_ratio) > 1e3 * opt.tolerance;
      rises = (window_ke >= 0 && ke > window_ke && out_of_balance) ? rises + 1 : 0;
      window_ke = ke;
      if (rises >= opt.energy_windows) {
        res.verdict = verdict::failed;
        res.reason = "kinetic energy kept rising while out of balance";
        break;
      }
      if constexpr (detail::slides_at_terminal_speed<Stepper>::value) {
        const double gain = res.max_displacement - window_displacement;
        const long windows_left = (opt.max_steps - steps) / opt.energy_window_steps;
        const bool sliding =
            out_of_balance && detail::projected_displacement(res.max_displacement, gain, last_gain,
                                                             windows_left) > fail_dist;
        // A creep too slow to pass the failure distance and too steady to come to rest within
        // the budget: the budget's verdict, undecided, is already known.
        const double excess = std::max(res.ratio / opt.tolerance, res.kinetic_ratio / kinetic_tol);
        const bool creeping =
            out_of_balance && !sliding &&
            detail::windows_to_rest(excess, gain, last_gain) > static_cast<double>(windows_left);
        slides = sliding ? slides + 1 : 0;
        creeps = creeping ? creeps + 1 : 0;
        last_gain = gain;
        window_displacement = res.max_displacement;
        if (slides >= opt.energy_windows) {
          res.verdict = verdict::failed;
          res.reason = "a sustained slide: at its pace over the last windows a block passes the "
                       "failure distance " +
                       std::to_string(fail_dist) + " m within the step budget";
          break;
        }
        if (creeps >= opt.energy_windows) {
          res.reason = "a steady creep: at its pace over the last windows the step budget ends "
                       "before it comes to rest or a block passes the failure distance " +
                       std::to_string(fail_dist) + " m (undecided, as the budget would be)";
          break;
        }
      }
    }
  }
  if (res.verdict == verdict::undecided && res.reason.empty()) res.reason = "step budget spent";
  for (int b : m.free_blocks())
    if (m.stage_displacement(b).norm() > opt.moving_fraction * fail_dist)
      res.moving_blocks.push_back(b);
  res.slipping_points = m.slipping_points();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

} // namespace fdem
