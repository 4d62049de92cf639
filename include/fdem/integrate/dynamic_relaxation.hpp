// The dynamic-relaxation stepper: central-difference (leapfrog) integration of rigid blocks under
// contact forces, gravity and a damping policy. One step = contact forces (per contact, into
// contact-ordered arrays), then per block: gather its contacts in a fixed order, damp, integrate.
// The sum order never depends on the thread count, so results are bitwise identical for any
// number of threads. No allocation, virtual call or exception inside a step.
#pragma once

#include "fdem/contact/force_kernel.hpp"
#include "fdem/damping/damping_policy.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/law/contact_law.hpp"
#include "fdem/parallel/openmp.hpp"

#include <cmath>
#include <type_traits>
#include <vector>

namespace fdem {

/// A per-step hook that does nothing (skipped at compile time).
struct no_hook {
  template <class Model> void operator()(const Model&, long) const {}
};

/// Central-difference dynamic relaxation with contact law `Law` and damping policy `Damping`.
template <class Law = mohr_coulomb_law, class Damping = local_damping> class dynamic_relaxation {
public:
  using law_type = Law;
  using damping_type = Damping;
  Law law{};
  Damping damping{};

  dynamic_relaxation() = default;
  dynamic_relaxation(Law l, Damping d) : law(l), damping(d) {}

  /// One step of size dt (opens its own parallel region).
  template <class Model> void do_step(Model& m, double dt) { do_steps(m, dt, 1); }

  /// `n` steps in one parallel region; `hook(model, step)` runs on one thread between steps.
  /// With `diagnose`, the last step records each block's unbalanced force and moment.
  template <class Model, class Hook = no_hook>
  void do_steps(Model& m, double dt, long n, Hook&& hook = {}, bool diagnose = false) {
    using T = typename Model::scalar;
    using Space = typename Model::space;
    detail::require_positive("do_steps time step dt [s]", dt); // a NaN step poisons every block
    detail::require(n >= 0, "do_steps step count", n, "must be >= 0");
    damping.prepare(dt);
    if (diagnose || Damping::kinetic) diag_.resize(static_cast<std::size_t>(m.num_blocks()) * 3);
    auto h = m.hot_view();
    double* diag = diag_.empty() ? nullptr : diag_.data();
    const T tdt = static_cast<T>(dt);
#pragma omp parallel
    {
      for (long s = 0; s < n; ++s) {
        int b0, b1;
        parallel::my_range(h.n_active_contacts, b0, b1);
        detail::contact_forces<Space>(h, law, tdt, b0, b1);
#pragma omp barrier
        parallel::my_range(h.n_free_blocks, b0, b1);
        const bool record = Damping::kinetic || (diagnose && s == n - 1);
        if (record)
          update_blocks<Space, true>(h, tdt, b0, b1, diag);
        else
          update_blocks<Space, false>(h, tdt, b0, b1, diag);
#pragma omp barrier
        if constexpr (Damping::kinetic) {
#pragma omp single
          {
            // Fixed-order sum: deterministic for any thread count.
            double ke = 0;
            for (int q = 0; q < h.n_free_blocks; ++q)
              ke += diag[3 * h.free_blocks[q] + 2];
            reset_ = ke < last_ke_;
            last_ke_ = reset_ ? 0.0 : ke;
          }
          if (reset_) {
            for (int q = b0; q < b1; ++q) {
              auto& k = h.kin[h.free_blocks[q]];
              for (auto& v : k.v)
                v = T(0);
              for (auto& w : k.w)
                w = T(0);
            }
#pragma omp barrier
          }
        }
        if constexpr (!std::is_same_v<std::decay_t<Hook>, no_hook>) {
#pragma omp single
          hook(static_cast<const Model&>(m), s);
        }
      }
    }
    m.advance(n, dt);
  }

  /// Per-block records of the last diagnosed step: |F|^2, |M|^2 and kinetic energy.
  const std::vector<double>& diagnostics() const { return diag_; }
  /// Forgets the kinetic-damping peak (call when a new stage starts).
  void reset() { last_ke_ = 0.0; }

private:
  template <class Space, bool Record, class Hot, class T>
  void update_blocks(const Hot& h, T dt, int begin, int end, double* diag) const {
    constexpr int D = Space::dim, R = Space::rot;
    for (int q = begin; q < end; ++q) {
      const int b = h.free_blocks[q];
      auto& k = h.kin[b];
      const auto& c = h.cst[b];
      T F[D], M[R];
      for (int d = 0; d < D; ++d)
        F[d] = c.weight[d];
      for (int r = 0; r < R; ++r)
        M[r] = T(0);
      for (int e = h.list_offset[b]; e < h.list_offset[b + 1]; ++e) {
        const int entry = h.list_entry[e];
        const int ct = entry >> 1;
        const T sgn = (entry & 1) ? T(1) : T(-1);
        const T* f = h.out_f + static_cast<std::ptrdiff_t>(ct) * D;
        const T* mo = h.out_m + static_cast<std::ptrdiff_t>(ct) * R;
        const T* p = h.p0 + static_cast<std::ptrdiff_t>(ct) * D;
        if constexpr (D == 2) {
          const T ry = p[0] - k.c[0], rz = p[1] - k.c[1];
          F[0] += sgn * f[0];
          F[1] += sgn * f[1];
          M[0] += sgn * (mo[0] + ry * f[1] - rz * f[0]);
        } else {
          const T r0 = p[0] - k.c[0], r1 = p[1] - k.c[1], r2 = p[2] - k.c[2];
          F[0] += sgn * f[0];
          F[1] += sgn * f[1];
          F[2] += sgn * f[2];
          M[0] += sgn * (mo[0] + r1 * f[2] - r2 * f[1]);
          M[1] += sgn * (mo[1] + r2 * f[0] - r0 * f[2]);
          M[2] += sgn * (mo[2] + r0 * f[1] - r1 * f[0]);
        }
      }
      if constexpr (Record) {
        // Constrained DOFs carry reactions, not unbalance: only free ones count.
        T f2 = 0, m2 = 0;
        for (int d = 0; d < D; ++d)
          if (c.inv_mass[d] != T(0)) f2 += F[d] * F[d];
        for (int r = 0; r < R; ++r)
          if (c.inv_inertia[r] != T(0)) m2 += M[r] * M[r];
        diag[3 * b] = static_cast<double>(f2);
        diag[3 * b + 1] = static_cast<double>(m2);
      }
      for (int d = 0; d < D; ++d)
        k.v[d] = damping.velocity(k.v[d], dt * c.inv_mass[d] * damping.force(F[d], k.v[d]));
      if constexpr (D == 2) {
        k.w[0] = damping.velocity(k.w[0], dt * c.inv_inertia[0] * damping.force(M[0], k.w[0]));
      } else {
        T Md[3];
        for (int r = 0; r < 3; ++r)
          Md[r] = damping.force(M[r], k.w[r]);
        const T* ii = c.inv_inertia; // xx yy zz xy xz yz
        const T a0 = ii[0] * Md[0] + ii[3] * Md[1] + ii[4] * Md[2];
        const T a1 = ii[3] * Md[0] + ii[1] * Md[1] + ii[5] * Md[2];
        const T a2 = ii[4] * Md[0] + ii[5] * Md[1] + ii[2] * Md[2];
        k.w[0] = damping.velocity(k.w[0], dt * a0);
        k.w[1] = damping.velocity(k.w[1], dt * a1);
        k.w[2] = damping.velocity(k.w[2], dt * a2);
      }
      for (int d = 0; d < D; ++d)
        k.u[d] += dt * k.v[d];
      for (int r = 0; r < R; ++r)
        k.th[r] += dt * k.w[r];
      if constexpr (Record) {
        T e = 0;
        for (int d = 0; d < D; ++d)
          e += c.mass * k.v[d] * k.v[d];
        if constexpr (D == 2) {
          e += c.inertia[0] * k.w[0] * k.w[0];
        } else {
          const T* I = c.inertia;
          const T* w = k.w;
          e += I[0] * w[0] * w[0] + I[1] * w[1] * w[1] + I[2] * w[2] * w[2] +
               2 * (I[3] * w[0] * w[1] + I[4] * w[0] * w[2] + I[5] * w[1] * w[2]);
        }
        diag[3 * b + 2] = 0.5 * static_cast<double>(e);
      }
    }
  }

  std::vector<double> diag_;
  double last_ke_ = 0.0;
  bool reset_ = false;
};

} // namespace fdem
