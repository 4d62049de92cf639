// The critical-depth and factor-of-safety searches that the checkpoint tests interrupt and
// resume (shared by the test and its child program, checkpoint_child.cpp): a small plane-strain
// slope whose weak set 1 fails a few stages in, so the search runs coarse stages and a
// bisection, and a block on an incline whose strength reduction brackets F in a dozen trials.
#pragma once

#include "core_scenes.hpp"

#include <fdem/fdem.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace checkpoint_scene {

using inner_stepper = fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping>;

/// The searches' stepper, slowed down by `pause` per call of do_steps (20 steps) in the child,
/// so that every stage or trial lasts long enough for the test to kill the child inside the next
/// one on a loaded machine; the pause changes no result. Its law and damping are the inner
/// stepper's (a checkpoint records their settings).
struct stepper : inner_stepper {
  std::chrono::microseconds pause{0};
  std::atomic<long>* calls = nullptr; ///< counts the calls of do_steps when set (copies too)
  template <class Model, class Hook = fdem::no_hook>
  void do_steps(Model& m, double dt, long n, Hook&& hook = {}, bool diagnose = false) {
    if (calls) ++*calls;
    if (pause.count() > 0) std::this_thread::sleep_for(pause);
    inner_stepper::do_steps(m, dt, n, std::forward<Hook>(hook), diagnose);
  }
};
using slope = fdem::slope_model<fdem::plane_strain>;

/// A 45 deg face 16 m high, 2 m spacings, set 1 at `theta_deg` with cohesion `c` [Pa] and no
/// tensile strength, sets 2 and 3 intact rock.
inline slope make(double theta_deg = 65.0, double c = 0.1e6) {
  fdem::slope_scene s;
  s.geometry = fdem::slope_geometry{fdem::deg(45), 26.0, 16.0, 2.0, 4.0};
  s.theta = fdem::deg(theta_deg);
  fdem::joint_material weak = fdem::paper_joint();
  weak.cohesion = c;
  weak.tensile_strength = 0.0;
  s.materials = {weak, fdem::paper_intact_rock(), fdem::paper_intact_rock()};
  return fdem::make_slope_model<fdem::plane_strain>(s);
}

/// Coarse stages every metre, bisected to 0.125 m.
inline fdem::critical_depth_options options(const std::string& checkpoint = {}) {
  fdem::critical_depth_options o;
  o.step = 1.0;
  o.resolution = 0.125;
  o.checkpoint = checkpoint;
  return o;
}

/// A 2 m x 1 m block on a fixed base tilted by 25 deg (phi 30 deg, c = sigma_t = 5 kPa,
/// F = 1.69 by the closed form of test_factor_of_safety), relaxed under gravity.
inline fdem::model<fdem::plane_strain> incline() {
  using namespace core_scenes;
  fdem::model<fdem::plane_strain> m(block_on_base_2d(2.0, 1.0), {joint(fdem::deg(30), 5e3, 5e3)},
                                    density);
  m.fix(0);
  m.set_gravity(tilted_gravity(fdem::deg(25)));
  inner_stepper st;
  fdem::relax(st, m);
  return m;
}

/// Strength reduction bracketed to 0.02, one trial per round.
inline fdem::fos_options fos_options(const std::string& checkpoint = {}) {
  fdem::fos_options o;
  o.tolerance = 0.02;
  o.trials_per_round = 1;
  o.checkpoint = checkpoint;
  return o;
}

/// Everything a search returns except wall times, and the final model state, as text with
/// exact (hexadecimal) floating-point values: two runs are bitwise equal when these are equal.
inline std::string describe(const fdem::critical_depth_result& r, const slope& sm) {
  std::ostringstream os;
  os << std::hexfloat << "found " << r.found << " depth " << r.depth << " failed " << r.failed_depth
     << " stages " << r.stages << " steps " << r.steps << " reason " << r.reason << "\n";
  auto relax = [&os](const fdem::relax_result& x) {
    os << fdem::to_string(x.verdict) << " (" << x.reason << ") steps " << x.steps << " dt " << x.dt
       << " ratio " << x.ratio << " kinetic " << x.kinetic_ratio << " ke " << x.kinetic_energy
       << " dmax " << x.max_displacement << " diverged " << x.diverged << " moving";
    for (int b : x.moving_blocks)
      os << ' ' << b;
    os << " slipping";
    for (const auto& p : x.slipping_points)
      os << ' ' << p.contact << ':' << p.point;
    os << "\n";
  };
  for (const auto& s : r.history) {
    os << "stage " << s.depth << " removed " << s.removed << " monitor " << s.monitor_displacement
       << ": ";
    relax(s.relax);
  }
  os << "failure: ";
  relax(r.failure);
  fdem::io::byte_writer w;
  fdem::io::put_state(w, sm.model.save());
  os << "state " << std::hex << fdem::io::fnv1a(w.bytes().data(), w.bytes().size()) << " bytes "
     << std::dec << w.bytes().size() << "\n";
  return os.str();
}

/// Everything a strength-reduction search returns except wall times, as exact text.
inline std::string describe(const fdem::fos_result& r) {
  std::ostringstream os;
  os << std::hexfloat << "found " << r.found << " fos " << r.fos << " [" << r.stable_factor << ", "
     << r.failed_factor << "] trials " << r.trials << " rounds " << r.rounds << " steps " << r.steps
     << " reason " << r.reason << "\n";
  for (const auto& t : r.history)
    os << "trial " << t.factor << " round " << t.round << " " << fdem::to_string(t.verdict)
       << " steps " << t.steps << " dmax " << t.max_displacement << " (" << t.reason << ")\n";
  os << "failure moving";
  for (int b : r.failure.moving_blocks)
    os << ' ' << b;
  os << " slipping";
  for (const auto& p : r.failure.slipping_points)
    os << ' ' << p.contact << ':' << p.point;
  os << " ratio " << r.failure.ratio << " ke " << r.failure.kinetic_energy << "\n";
  return os.str();
}

} // namespace checkpoint_scene
