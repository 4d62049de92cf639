// Shared pieces of fdem's benchmarks: lattice models (cached between benchmarks), a STREAM-like
// triad that gives the bandwidth roofline, the bytes one step streams, and the counters that every
// step and kernel benchmark reports.
#pragma once

#include <fdem/fdem.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdlib>
#include <map>
#include <memory>
#include <vector>

namespace fdem_bench {

constexpr double pi = 3.14159265358979323846;

/// Three orthogonal joint sets at spacing 1: normals +x, +y, +z (paper joint material).
inline std::vector<fdem::joint_set> cubic_sets() {
  std::vector<fdem::joint_set> sets(3);
  sets[0].dip_direction = 0.0;
  sets[0].dip = pi / 2;
  sets[1].dip_direction = pi / 2;
  sets[1].dip = pi / 2;
  sets[2].dip_direction = 0.0;
  sets[2].dip = 0.0;
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
    sets[static_cast<std::size_t>(k)].name = names[k];
  return sets;
}

/// A cubic lattice domain: ny x nz cells in section, nx along x (ignored in plane strain).
inline fdem::prism_domain lattice_domain(int nx, int ny, int nz) {
  return fdem::prism_domain{fdem::rectangle(0, 0, ny, nz), static_cast<double>(nx)};
}

template <class Space> fdem::rock_mass<Space> generate(int nx, int ny, int nz) {
  if constexpr (Space::dim == 3)
    return fdem::generate_3d(cubic_sets(), lattice_domain(nx, ny, nz));
  else
    return fdem::generate_plane_strain(cubic_sets(), lattice_domain(nx, ny, nz));
}

/// Vertical coordinate of a block's centroid (z is the last model axis in both spaces).
template <class Model> double height(const Model& m, int b) { return m.centroid(b)(Model::D - 1); }

/// A lattice with its bottom layer fixed, under gravity; with `lock_rotation` every free block
/// also has its three rotations constrained.
template <class Space, class T>
std::unique_ptr<fdem::model<Space, T>> make_lattice(int nx, int ny, int nz, bool lock_rotation) {
  auto m = std::make_unique<fdem::model<Space, T>>(generate<Space>(nx, ny, nz), 2650.0);
  std::vector<int> bottom, others;
  for (int b = 0; b < m->num_blocks(); ++b)
    (height(*m, b) < 1.0 ? bottom : others).push_back(b);
  m->constrain_all(bottom, fdem::dof_all);
  if (lock_rotation) m->constrain_all(others, fdem::dof_rx | fdem::dof_ry | fdem::dof_rz);
  return m;
}

/// The one cached model (type-erased, so that one model lives at a time whatever its type).
struct model_cache {
  std::shared_ptr<void> model, start; // the model and its state when built

  std::array<int, 6> key{-1, -1, -1, -1, -1, -1};
};
inline model_cache& cache() {
  static model_cache c;
  return c;
}

/// The lattice nx x ny x nz, built on first use and kept until another model is asked for (the
/// 256k-block ones take GiBs), so benchmarks sharing a model are registered one after another.
template <class Space, class T>
fdem::model<Space, T>& lattice(int nx, int ny, int nz, bool lock_rotation = false) {
  auto& c = cache();
  const std::array<int, 6> want{
      nx, ny, nz, Space::dim, static_cast<int>(sizeof(T)), lock_rotation ? 1 : 0};
  if (!c.model || c.key != want) {
    c.model.reset();
    c.start.reset();
    auto m = make_lattice<Space, T>(nx, ny, nz, lock_rotation);
    c.start = std::make_shared<fdem::model_state<Space, T>>(m->save());
    c.model = std::move(m);
    c.key = want;
  }
  return *static_cast<fdem::model<Space, T>*>(c.model.get());
}

/// The state the cached lattice had when it was built (call lattice() first).
template <class Space, class T> const fdem::model_state<Space, T>& lattice_start() {
  return *static_cast<const fdem::model_state<Space, T>*>(cache().start.get());
}

// ---- bandwidth roofline --------------------------------------------------------------------

/// a[i] = b[i] + s c[i] over [0, n), statically shared between the current team's threads.
inline void triad(double* a, const double* b, const double* c, double s, std::ptrdiff_t n) {
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i)
    a[i] = b[i] + s * c[i];
}

/// Elements per triad array: 3 x 128 MiB, far beyond any cache on the machines we use.
constexpr std::ptrdiff_t triad_elements = std::ptrdiff_t(1) << 24;
/// STREAM's convention: 24 bytes per element (read b, read c, write a; write-allocate not counted).
constexpr double triad_bytes_per_element = 24.0;

/// Best-of-10 triad bandwidth [bytes/s] with `threads` threads, measured once per thread count
/// in this process; it is the roofline that `bandwidth_fraction` refers to.
inline double triad_bandwidth(int threads) {
  static std::map<int, double> cache;
  auto it = cache.find(threads);
  if (it != cache.end()) return it->second;
  fdem::parallel::set_threads(threads);
  const std::ptrdiff_t n = triad_elements;
  std::vector<double> a, b, c;
  a.resize(static_cast<std::size_t>(n));
  b.resize(static_cast<std::size_t>(n));
  c.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) { // first touch by the thread that streams it
    a[static_cast<std::size_t>(i)] = 0.0;
    b[static_cast<std::size_t>(i)] = 1.0;
    c[static_cast<std::size_t>(i)] = 2.0;
  }
  double best = 0.0;
  for (int r = 0; r < 10; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    triad(a.data(), b.data(), c.data(), 3.0, n);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(a.data());
    best = std::max(best, triad_bytes_per_element * static_cast<double>(n) / s);
  }
  cache[threads] = best;
  return best;
}

// ---- bytes streamed -------------------------------------------------------------------------

/// Bytes the contact kernel streams per step, counted from the arrays it touches (each array once
/// per pass, reads plus writes, write-allocate not counted): per active contact its index, block
/// pair, material, frame, centroid and lump-point geometry, the shear forces and flags (read and
/// written) and its force and moment (written); per block the kinematic state, read once.
/// Mirrors the hot layout of fdem::model (model.hpp); keep the two in step.
template <class Model> double kernel_bytes(const Model& m) {
  using T = typename Model::scalar;
  constexpr double D = Model::D, R = Model::R, P = Model::P, NS = Model::NS;
  constexpr double t = sizeof(T), i32 = 4;
  constexpr double frame = D == 3 ? 2 * D : D;       // normal (+ tangent in 3D)
  constexpr double offsets = D == 3 ? 2 * P : P;     // a (+ b in 3D)
  constexpr double per_contact = 4 * i32             // active index, i, j, material
                                 + (frame + D) * t   // frame, patch centroid
                                 + (offsets + P) * t // offsets, areas
                                 + 2 * P * NS * t    // shear forces read and written
                                 + 2 * P * 1.0       // flags read and written
                                 + (D + R) * t;      // force and moment written
  return m.num_active_contacts() * per_contact +
         m.num_blocks() * static_cast<double>(sizeof(typename Model::kinematics));
}

/// Bytes the whole step streams: the kernel's, plus per block what the sweep reads and writes
/// besides (its own-contact offset, its free-list index if free, its constants, its state written
/// back, its force and moment sums read and written).
template <class Model> double step_bytes(const Model& m) {
  using T = typename Model::scalar;
  constexpr double D = Model::D, R = Model::R;
  constexpr double t = sizeof(T), i32 = 4;
  const double per_block = i32 + static_cast<double>(sizeof(typename Model::constants)) +
                           (2 * D + 2 * R) * t // u, th, v, w written
                           + 2 * (D + R) * t;  // sums read and written
  return kernel_bytes(m) + m.num_blocks() * per_block + m.num_free_blocks() * i32;
}

// ---- counters -------------------------------------------------------------------------------

/// Times the benchmark loop with wall time (OpenMP threads do the work) and sets the counters:
/// lump_points_per_second, contacts_per_second, blocks_per_second (all blocks x steps),
/// ns_per_contact, us_per_step, bytes_per_lump_point and bandwidth_fraction (of the triad).
struct step_counters {
  double contacts = 0, points_per_contact = 0, blocks = 0, bytes_per_step = 0;
  int threads = 1;

  void set(benchmark::State& state, long steps, double seconds) const {
    const double s = static_cast<double>(steps);
    using C = benchmark::Counter;
    state.counters["lump_points_per_second"] = C(contacts * points_per_contact * s, C::kIsRate);
    state.counters["contacts_per_second"] = C(contacts * s, C::kIsRate);
    state.counters["blocks_per_second"] = C(blocks * s, C::kIsRate);
    state.counters["ns_per_contact"] = contacts > 0 ? seconds * 1e9 / (contacts * s) : 0.0;
    state.counters["us_per_step"] = seconds * 1e6 / s;
    state.counters["bytes_per_lump_point"] =
        contacts > 0 ? bytes_per_step / (contacts * points_per_contact) : 0.0;
    state.counters["bandwidth_fraction"] = bytes_per_step * s / seconds / triad_bandwidth(threads);
    state.counters["threads"] = threads;
  }
};

template <class Model> step_counters counters_for(const Model& m, int threads, bool whole_step) {
  step_counters c;
  c.contacts = m.num_active_contacts();
  c.points_per_contact = Model::P;
  c.blocks = m.num_blocks();
  c.bytes_per_step = whole_step ? step_bytes(m) : kernel_bytes(m);
  c.threads = threads;
  return c;
}

using clock = std::chrono::steady_clock;
inline double seconds_since(clock::time_point t0) {
  return std::chrono::duration<double>(clock::now() - t0).count();
}

/// Steps per benchmark iteration: relax() checks convergence every 20 steps, so a do_steps call
/// of 20 steps (one parallel region) is what a relaxation pays.
constexpr long steps_per_call = 20;

/// The whole step: `do_steps(m, dt, steps_per_call)` per iteration, `threads` OpenMP threads.
template <class Model, class Stepper>
void run_steps(benchmark::State& state, Model& m, Stepper& st, int threads) {
  triad_bandwidth(threads); // measured outside the timed loop
  fdem::parallel::set_threads(threads);
  const double dt = m.stable_time_step(0.8);
  st.do_steps(m, dt, steps_per_call); // warm: thread team, caches
  long steps = 0;
  const auto t0 = clock::now();
  for (auto _ : state) {
    st.do_steps(m, dt, steps_per_call);
    steps += steps_per_call;
  }
  const double secs = seconds_since(t0);
  counters_for(m, threads, true).set(state, steps, secs);
}

} // namespace fdem_bench
