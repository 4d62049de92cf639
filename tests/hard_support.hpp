// Shared helpers of the hard-case stability suite (test_hard_cases*.cpp): small scenes, the
// no-NaN-anywhere check and the energy bound of a damped or frictional run.
#pragma once

#include <fdem/fdem.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace hard {

using shape2 = fdem::block_shape<fdem::plane_strain>;
using shape3 = fdem::block_shape<fdem::space_3d>;
using model2 = fdem::model<fdem::plane_strain>;

constexpr double g = 9.81;
constexpr double rho = 2650.0;

/// A rectangle [y0, y1] x [z0, z1] with every edge tagged `tag`.
inline shape2 rect(double y0, double z0, double y1, double z1, int tag = 0) {
  return {fdem::rectangle(y0, z0, y1, z1), {tag, tag, tag, tag}};
}

/// An axis-aligned box with every face tagged `tag`.
inline shape3 box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int tag = 0) {
  return {fdem::geometry::parallelepiped(
      {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()},
      {lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()}, {tag, tag, tag})};
}

/// A cohesionless joint without tensile strength (the hard cases' default): phi in degrees.
inline fdem::joint_material joint(double phi_deg, double kn = 1e9, double ks = 0.4e9,
                                  double cohesion = 0.0, double tensile = 0.0) {
  fdem::joint_material m;
  m.normal_stiffness = kn;
  m.shear_stiffness = ks;
  m.friction_angle = fdem::deg(phi_deg);
  m.cohesion = cohesion;
  m.tensile_strength = tensile;
  return m;
}

/// Gravity of a table tilted by beta about x: the down-slope direction is +y.
inline Eigen::Vector3d tilted(double beta) {
  return {0.0, g * std::sin(beta), -g * std::cos(beta)};
}

using local_stepper = fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping>;

/// A b x h block (block 1) resting on a wide fixed base (block 0) at z = 0, tilted by beta.
inline model2 block_on_base(double b, double h, const fdem::joint_material& mat, double beta) {
  model2 m({rect(-2.0, -1.0, b + 2.0, 0.0), rect(0.0, 0.0, b, h)}, {mat}, rho);
  m.fix(0);
  m.set_gravity(tilted(beta));
  return m;
}

/// Where the state first holds a NaN or an Inf ("" when it is finite everywhere). Checked:
/// every mutable array of the model - each block's displacement, rotation, velocity, angular
/// velocity, centroid and stage origin (through stage_displacement), the stepper's per-block
/// force and moment sums, and each contact's force, moment and stored shear forces - and the
/// energy terms computed from them. (The rest of the model - shapes, contact geometry, masses -
/// is fixed at construction from validated input.)
template <class Model> std::string first_non_finite(Model& m) {
  using M = std::decay_t<Model>;
  for (int b = 0; b < m.num_blocks(); ++b) {
    if (!m.displacement(b).allFinite()) return "displacement of block " + std::to_string(b);
    if (!m.rotation(b).allFinite()) return "rotation of block " + std::to_string(b);
    if (!m.velocity(b).allFinite()) return "velocity of block " + std::to_string(b);
    if (!m.angular_velocity(b).allFinite()) return "angular velocity of block " + std::to_string(b);
    if (!m.centroid(b).allFinite()) return "centroid of block " + std::to_string(b);
    if (!m.stage_displacement(b).allFinite())
      return "stage displacement of block " + std::to_string(b);
  }
  const auto h = m.hot_view();
  const auto nc = static_cast<std::size_t>(m.num_contacts());
  const auto nb = static_cast<std::size_t>(m.num_blocks());
  auto finite = [](const auto* p, std::size_t n) {
    return std::all_of(p, p + n, [](auto x) { return std::isfinite(x); });
  };
  if (!finite(h.out_f, nc * M::D)) return "a contact force";
  if (!finite(h.out_m, nc * M::R)) return "a contact moment";
  if (!finite(h.fs, nc * M::P * M::NS)) return "a stored shear force";
  if (!finite(h.acc, nb * (M::D + M::R))) return "a block's force sum";
  const auto e = m.energy();
  if (!std::isfinite(e.kinetic) || !std::isfinite(e.strain) || !std::isfinite(e.gravity))
    return "an energy term";
  return {};
}

/// No NaN or Inf anywhere in the state (first_non_finite).
template <class Model> void require_finite_state(Model& m) {
  const std::string bad = first_non_finite(m);
  INFO("non-finite: " << bad);
  REQUIRE(bad.empty());
}

/// Energy samples of a run: total (kinetic + strain + gravity potential), kinetic and strain.
/// As an observer of relax() it samples at every convergence check.
struct energy_trace {
  std::vector<double> total, kinetic, strain;
  template <class Model> void record(const Model& m) {
    const auto e = m.energy();
    total.push_back(e.total());
    kinetic.push_back(e.kinetic);
    strain.push_back(e.strain);
  }
  template <class Model> void operator()(const Model& m, const fdem::observation&) { record(m); }
};

/// "Energy never grows without a source", for a run with damping or friction (sinks only).
///
/// How the leapfrog fluctuation is bounded: after a step the state holds x_{n+1}, the half-step
/// velocity v_{n+1/2} and shear forces of x_n, so energy() differs from the integrator's exactly
/// conserved (undamped) or non-increasing (damped) shadow energy by -dt/2 F_net . v (the
/// half-step offset of kinetic against potential energy) plus dt F_shear . v (the shear lag).
/// With F^T M^-1 F <= 2 omega_max^2 U and v^T M v = 2 K both are at most
/// omega_max dt sqrt(U K) and 2 omega_max dt sqrt(U K): delta_k = 3 omega_max dt sqrt(S K_k),
/// with S bounding U (the largest strain energy plus the range of the total, which covers the
/// energy of oscillation about equilibrium). It is first order in omega dt (not dt^2, because
/// the velocity is staggered) but vanishes with the kinetic energy, so once a run settles any
/// rise is an error. Asserted: E_k - E_j <= delta_j + delta_k + round-off for all j < k;
/// energy_excess() is the largest violation (<= 0 when the bound holds); round-off
/// `round_rel` of the largest energy term: 1e-12 in double (a few hundred double
/// products per sum, each good to 1e-16); a float model's state carries 6e-8 relative
/// rounding per step, and relax_checked passes 1e3 float epsilons (1.2e-4) for it.
inline double energy_excess(const energy_trace& t, double omega_dt, double round_rel,
                            std::size_t* where = nullptr) {
  if (t.total.empty()) return 0.0;
  const auto [lo, hi] = std::minmax_element(t.total.begin(), t.total.end());
  const double s = *std::max_element(t.strain.begin(), t.strain.end()) + (*hi - *lo);
  const double round = round_rel * (s + std::max(std::abs(*lo), std::abs(*hi)));
  double lowest = std::numeric_limits<double>::infinity(); // min over j < k of E_j + delta_j
  double worst = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < t.total.size(); ++k) {
    const double delta = 3.0 * omega_dt * std::sqrt(s * std::max(t.kinetic[k], 0.0));
    const double excess = t.total[k] - delta - lowest - round;
    if (excess > worst) {
      worst = excess;
      if (where) *where = k;
    }
    lowest = std::min(lowest, t.total[k] + delta);
  }
  return worst;
}

inline void require_energy_non_increasing(const energy_trace& t, double omega_dt,
                                          double round_rel = 1e-12) {
  REQUIRE(!t.total.empty());
  std::size_t k = 0;
  const double worst = energy_excess(t, omega_dt, round_rel, &k);
  INFO("energy rose beyond the leapfrog bound at sample " << k << " of " << t.total.size() << " by "
                                                          << worst << " J");
  REQUIRE(worst <= 0.0);
}

/// omega_max dt of a relaxation: relax runs at dt = f 2 / omega_max, so omega_max dt = 2 dt /
/// (the stable limit).
template <class Model> double omega_dt(const Model& m, double dt) {
  const double limit = m.stable_time_step(1.0);
  return std::isfinite(limit) ? 2.0 * dt / limit : 0.0;
}

/// relax() with an energy trace (first sample before the first step), then the energy and
/// finiteness checks every hard case makes.
template <class Stepper, class Model>
fdem::relax_result relax_checked(Stepper& st, Model& m, const fdem::relax_options& opt = {}) {
  energy_trace trace;
  trace.record(m);
  const fdem::relax_result r = fdem::relax(st, m, opt, trace);
  if (std::getenv("FDEM_HARD_REPORT")) // one line per relaxation, for the suite's report
    std::printf("%s: %s (%s) after %ld steps, R %.3g, R_k %.3g, dmax %.3g m, %.3f s\n",
                Catch::getResultCapture().getCurrentTestName().c_str(), fdem::to_string(r.verdict),
                r.reason.c_str(), r.steps, r.ratio, r.kinetic_ratio, r.max_displacement,
                r.wall_seconds);
  INFO("verdict " << fdem::to_string(r.verdict) << " (" << r.reason << ") after " << r.steps
                  << " steps, ratio " << r.ratio << ", kinetic ratio " << r.kinetic_ratio);
  require_finite_state(m);
  CHECK_FALSE(r.diverged);
  using T = typename std::decay_t<Model>::scalar;
  const double round_rel =
      std::is_same_v<T, double> ? 1e-12 : 1e3 * std::numeric_limits<T>::epsilon();
  require_energy_non_increasing(trace, omega_dt(m, r.dt), round_rel);
  return r;
}

/// A stepper that checks every relaxation it is driven through, for the layers above relax()
/// (run_stage, find_critical_depth, sweeps) that take a stepper but no observer. relax() calls
/// reset() once before its first step: that closes the previous relaxation's energy trace and
/// starts a new one, so each stage is checked on its own (removing blocks between stages takes
/// their kinetic, strain and potential energy out of the sum: not a source, but not a sink
/// either, so a trace must not span it). Each do_steps() call is one sample (a convergence
/// check, every 20 steps by default), sampled before the first step too. Thread-safe to use one
/// per thread; it asserts nothing itself (Catch2 assertions are not thread-safe): read
/// `worst_excess` (<= 0 when every trace held the bound of energy_excess()) and `non_finite`
/// ("" when no sample saw a NaN or Inf) after close().
template <class Inner> struct energy_checked_stepper {
  using law_type = typename Inner::law_type;
  using damping_type = typename Inner::damping_type;
  Inner inner{};
  double round_rel = 1e-12;
  double worst_excess = -std::numeric_limits<double>::infinity();
  std::string non_finite;
  int traces = 0; ///< relaxations checked
  long samples = 0;

  void reset() {
    close();
    inner.reset();
  }
  const std::vector<double>& diagnostics() const { return inner.diagnostics(); }
  template <class Model, class Hook = fdem::no_hook>
  void do_steps(Model& m, double dt, long n, Hook&& hook = {}, bool diagnose = false) {
    if (trace_.total.empty()) {
      omega_dt_ = omega_dt(m, dt);
      sample(m);
    }
    inner.do_steps(m, dt, n, std::forward<Hook>(hook), diagnose);
    sample(m);
  }
  /// Ends the current trace (call after the last relaxation).
  void close() {
    if (trace_.total.empty()) return;
    worst_excess = std::max(worst_excess, energy_excess(trace_, omega_dt_, round_rel));
    ++traces;
    trace_ = {};
  }

private:
  template <class Model> void sample(Model& m) {
    ++samples;
    if (non_finite.empty()) non_finite = first_non_finite(m);
    trace_.record(m);
  }
  energy_trace trace_;
  double omega_dt_ = 0.0;
};

/// The checks every hard case makes, on an energy_checked_stepper after its last relaxation.
template <class Inner> void require_checked(energy_checked_stepper<Inner>& st) {
  st.close();
  INFO(st.traces << " relaxations, " << st.samples << " samples; worst energy excess "
                 << st.worst_excess << " J; non-finite: '" << st.non_finite << "'");
  REQUIRE(st.traces > 0);
  REQUIRE(st.non_finite.empty());
  REQUIRE(st.worst_excess <= 0.0);
}

/// Runs with one OpenMP thread for the lifetime of the guard (tiny models: a barrier per step
/// would cost more than the step), then restores the previous count.
struct one_thread {
  int saved = fdem::parallel::max_threads();
  one_thread() { fdem::parallel::set_threads(1); }
  ~one_thread() { fdem::parallel::set_threads(saved); }
  one_thread(const one_thread&) = delete;
  one_thread& operator=(const one_thread&) = delete;
};

} // namespace hard
