// The dynamic-relaxation stepper: central-difference (leapfrog) integration of rigid blocks under
// contact forces, gravity, the model's external loads and a damping policy. One step is one sweep
// over the blocks in index order: each contact is computed at its earlier block (from the state at
// the start of the step) and added to both blocks' sums, and each block is damped and integrated as
// soon as all its contacts are in, while its data are still in cache. Each block sums its contacts
// in ascending contact order whatever the thread count, so results are bitwise identical for any
// number of threads. No allocation, virtual call or exception inside a step.
#pragma once

#include "fdem/contact/force_kernel.hpp"
#include "fdem/damping/damping_policy.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/law/contact_law.hpp"
#include "fdem/parallel/openmp.hpp"

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

namespace fdem {

namespace detail {
/// Whether a contact law has validate() (user laws need not).
template <class L, class = void> struct has_validate : std::false_type {};
template <class L>
struct has_validate<L, std::void_t<decltype(std::declval<const L&>().validate())>>
    : std::true_type {};
/// Whether a damping policy asks for Rayleigh-quotient estimates (`adaptive`, see
/// adaptive_damping.hpp; user policies need not say).
template <class D, class = void> struct is_adaptive_damping : std::false_type {};
template <class D>
struct is_adaptive_damping<D, std::void_t<decltype(D::adaptive)>>
    : std::bool_constant<D::adaptive> {};
} // namespace detail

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
  /// Models with fewer active contacts step on one thread: a team's barriers cost more than the
  /// work (results are the same either way).
  int min_parallel_contacts = 256;
  /// Instruction set of the contact kernel: by default the one measured fastest for the model
  /// (simd_isa_for_model; FDEM_SIMD in the environment overrides it). Every choice gives
  /// bitwise the same results (no FMA contraction in the lanes); a law whose `lanes` trait is
  /// false (point_context.hpp: any slot not of the stock kind, or one that needs the point's
  /// context) always runs scalar.
  simd_isa simd = simd_isa::automatic;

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
    if constexpr (detail::has_validate<Law>::value) law.validate();
    damping.prepare(dt);
    if (diagnose || Damping::kinetic) diag_.resize(static_cast<std::size_t>(m.num_blocks()) * 3);
    if constexpr (adaptive) {
      rayleigh_.resize(static_cast<std::size_t>(m.num_blocks()) * rayleigh_stride<Space>);
      if (rayleigh_blocks_ != m.num_blocks()) fresh_ = true; // a new model: no last force
      rayleigh_blocks_ = m.num_blocks();
    }
    auto h = m.hot_view();
    isa_ = lanes_possible(m) ? resolve_simd_isa_for<Space>(simd) : simd_isa::scalar;
    double* diag = diag_.empty() ? nullptr : diag_.data();
    double* ray = rayleigh_.empty() ? nullptr : rayleigh_.data();
    const int window0 = window_;
    const bool fresh0 = fresh_;
    const T tdt = static_cast<T>(dt);
    // The team: this thread's budget (a job runner may raise it between calls) or the OpenMP
    // setting. No result depends on it.
    const int team = parallel::region_threads();
    (void)team; // serial builds have no region
    FDEM_OMP(parallel if (h.n_active_contacts >= min_parallel_contacts) num_threads(team)) {
      // This thread's share of the sweep: blocks [blo, bhi), the free ones [f0, f1) of the free
      // list; blocks [zone, bhi) have contacts with the next share's blocks.
      const share sh = sweep_share(h);
      const int f0 = lower_index(h.free_blocks, 0, h.n_free_blocks, sh.blo);
      const int f1 = lower_index(h.free_blocks, f0, h.n_free_blocks, sh.bhi);
      reset_sums<Space>(h, sh.blo, sh.bhi);
      FDEM_OMP(barrier)
      for (long s = 0; s < n; ++s) {
        // Phase A: the contacts that reach into the next share, before it moves its blocks.
        if (sh.zone < sh.bhi)
          detail::contacts_reaching<Space>(h, law, tdt, h.own_offset[sh.zone], h.own_offset[sh.bhi],
                                           sh.bhi);
        FDEM_OMP(barrier)
        // Phase B: the sweep over this share's blocks. Contact forces are written out (out_f,
        // out_m) in the last step only: the blocks' sums need no copy, and it saves the bytes.
        const bool last = s == n - 1;
        if constexpr (Damping::kinetic) {
          if (last)
            sweep<Space, true, true>(h, tdt, sh, f0, diag, {ray, fresh0 && s == 0});
          else
            sweep<Space, true, false>(h, tdt, sh, f0, diag, {ray, fresh0 && s == 0});
        } else {
          if (!last)
            sweep<Space, false, false>(h, tdt, sh, f0, diag, {ray, fresh0 && s == 0});
          else if (diagnose)
            sweep<Space, true, true>(h, tdt, sh, f0, diag, {ray, fresh0 && s == 0});
          else
            sweep<Space, false, true>(h, tdt, sh, f0, diag, {ray, fresh0 && s == 0});
        }
        FDEM_OMP(barrier)
        if constexpr (adaptive) {
          if ((window0 + s + 1) % damping.refresh_steps == 0) {
            FDEM_OMP(single)
            observe_window<Space>(h, ray); // single's barrier: every thread sees the new c
          }
        }
        if constexpr (Damping::kinetic) {
          FDEM_OMP(single) {
            // Fixed-order sum: deterministic for any thread count.
            double ke = 0;
            for (int q = 0; q < h.n_free_blocks; ++q)
              ke += diag[3 * h.free_blocks[q] + 2];
            reset_ = ke < last_ke_;
            last_ke_ = reset_ ? 0.0 : ke;
          }
          if (reset_) {
            // The peak was at the previous step: back the blocks up to it (u -= dt v) and stop
            // them there. Stopping them where they are would lose this step's displacement from
            // the shear springs (their increment is v dt, and v would be 0 in the next step):
            // a slip without friction, which lets a slope creep and gain energy.
            for (int q = f0; q < f1; ++q) {
              auto& k = h.kin[h.free_blocks[q]];
              for (int d = 0; d < Space::dim; ++d) {
                k.u[d] -= tdt * k.v[d];
                k.v[d] = T(0);
              }
              for (int r = 0; r < Space::rot; ++r) {
                k.th[r] -= tdt * k.w[r];
                k.w[r] = T(0);
              }
            }
            FDEM_OMP(barrier)
          }
        }
        if constexpr (!std::is_same_v<std::decay_t<Hook>, no_hook>) {
          FDEM_OMP(single)
          hook(static_cast<const Model&>(m), s);
        }
      }
    }
    if constexpr (adaptive) {
      window_ = static_cast<int>((window0 + n) % damping.refresh_steps);
      fresh_ = fresh_ && n == 0;
    }
    m.advance(n, dt);
  }

  /// Per-block records of the last diagnosed step: |F|^2, |M|^2 and kinetic energy.
  const std::vector<double>& diagnostics() const { return diag_; }
  /// Forgets the kinetic-damping peak and the adaptive damping's estimate (call when a new stage
  /// starts).
  void reset() {
    last_ke_ = 0.0;
    if constexpr (adaptive) {
      damping.restart();
      fresh_ = true;
      window_ = 0;
    }
  }

  /// The instruction set the last do_steps ran (after `automatic` and FDEM_SIMD).
  simd_isa simd_in_use() const { return isa_; }

private:
  /// Lanes need the stock laws and element offsets that fit the gathers' 32-bit indices.
  template <class Model> static bool lanes_possible(const Model& m) {
    constexpr long long per_contact = Model::P * Model::NS, per_block = 3 * Model::D + 2 * Model::R;
    return detail::lanes_for_law<Law> &&
           static_cast<long long>(m.num_contacts()) * per_contact < (1LL << 31) &&
           static_cast<long long>(m.num_blocks()) * per_block < (1LL << 31);
  }

  /// Blocks per chunk of the sweep: a chunk's own contacts are computed, then its free blocks
  /// are integrated while their sums and state are still in L1.
  static constexpr int chunk = 32;

  /// First index in [lo, hi) of the ascending array `a` whose value is >= v (hi if none).
  static int lower_index(const std::int32_t* a, int lo, int hi, int v) {
    while (lo < hi) {
      const int mid = lo + (hi - lo) / 2;
      if (a[mid] < v)
        lo = mid + 1;
      else
        hi = mid;
    }
    return lo;
  }

  struct share {
    int blo, bhi, zone;
  };

  /// This thread's share of the block range: equal parts of (own contacts + blocks). The
  /// results never depend on it: each contact is computed once from the state at the start of
  /// the step, and each block sums its contacts in ascending order. A share must not have
  /// contacts past the next share (it would race with it); tiny models where one would are
  /// swept by one thread.
  template <class Hot> static share sweep_share(const Hot& h) {
    const int nt = parallel::team_size(), t = parallel::thread_id(), nb = h.n_blocks;
    const long long total = static_cast<long long>(h.own_offset[nb]) + nb;
    auto start = [&](int k) {
      if (k <= 0) return 0;
      if (k >= nt) return nb;
      const long long want = total * k / nt;
      int lo = 0, hi = nb;
      while (lo < hi) { // first b with own_offset[b] + b >= want
        const int mid = lo + (hi - lo) / 2;
        if (static_cast<long long>(h.own_offset[mid]) + mid < want)
          lo = mid + 1;
        else
          hi = mid;
      }
      return lo;
    };
    bool split = nt > 1;
    for (int k = 1; k + 1 < nt && split; ++k) {
      const int b = start(k);
      split = b == 0 || h.reach[b - 1] < start(k + 1);
    }
    share s;
    s.blo = split ? start(t) : (t == 0 ? 0 : nb);
    s.bhi = split ? start(t + 1) : nb;
    s.zone = s.bhi < nb ? lower_index(h.reach, s.blo, s.bhi, s.bhi) : s.bhi;
    return s;
  }

  /// Sums of blocks [b0, b1) back to (weight, 0), or (weight + external force, external moment)
  /// when the model has external loads, ready for the next step's contacts. Without loads this
  /// is the code it always was: a dry scene's sums are bitwise those of before.
  template <class Space, class Hot> static void reset_sums(const Hot& h, int b0, int b1) {
    constexpr int D = Space::dim, W = Space::dim + Space::rot;
    if (h.load) {
      for (int b = b0; b < b1; ++b) {
        auto* a = h.acc + static_cast<std::ptrdiff_t>(b) * W;
        const auto* l = h.load + static_cast<std::ptrdiff_t>(b) * W;
        const auto& c = h.cst[b];
        for (int d = 0; d < D; ++d)
          a[d] = c.weight[d] + l[d];
        for (int r = D; r < W; ++r)
          a[r] = l[r];
      }
      return;
    }
    for (int b = b0; b < b1; ++b) {
      auto* a = h.acc + static_cast<std::ptrdiff_t>(b) * W;
      const auto& c = h.cst[b];
      for (int d = 0; d < D; ++d)
        a[d] = c.weight[d];
      for (int r = D; r < W; ++r)
        a[r] = 0;
    }
  }

  /// Phase B in chunks of blocks: each chunk's own contacts (those reaching the next share were
  /// computed in phase A: only their own half is added), then its free blocks; `fq` walks the
  /// free list.
  /// Where this step's Rayleigh-quotient terms go (adaptive damping only); `fresh`: the blocks'
  /// recorded forces are not of this stage, so this step only records them.
  struct rayleigh_step {
    double* terms;
    bool fresh;
  };

  template <class Space, bool Record, bool Out, class Hot, class T>
  void sweep(const Hot& h, T dt, const share& sh, int fq, double* diag, rayleigh_step ray) const {
    for (int b = sh.blo; b < sh.bhi; b += chunk) {
      const int e = b + chunk < sh.bhi ? b + chunk : sh.bhi;
      detail::contacts_sweep_isa<Space, Out>(isa_, h, law, dt, h.own_offset[b], h.own_offset[e],
                                             e <= sh.zone ? h.n_blocks : sh.bhi);
      const int fe = lower_index(h.free_blocks, fq, h.n_free_blocks, e);
      update_blocks<Space, Record>(h, dt, fq, fe, diag, ray);
      reset_sums<Space>(h, b, e);
      fq = fe;
    }
  }

  template <class Space, bool Record, class Hot, class T>
  void update_blocks(const Hot& h, T dt, int begin, int end, double* diag,
                     rayleigh_step ray) const {
    constexpr int D = Space::dim, R = Space::rot;
    for (int q = begin; q < end; ++q) {
      const int b = h.free_blocks[q];
      auto& k = h.kin[b];
      const auto& c = h.cst[b];
      const T* sum = h.acc + static_cast<std::ptrdiff_t>(b) * (D + R);
      T F[D], M[R];
      for (int d = 0; d < D; ++d)
        F[d] = sum[d];
      for (int r = 0; r < R; ++r)
        M[r] = sum[D + r];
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
      if constexpr (adaptive)
        rayleigh_terms<Space>(k, c, dt, F, M, ray.fresh,
                              ray.terms + static_cast<std::ptrdiff_t>(rayleigh_stride<Space>) * b);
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

  static constexpr bool adaptive = detail::is_adaptive_damping<Damping>::value;
  /// Per block: the last step's force and moment, then sum du.(-dF) and sum du.M du.
  template <class Space> static constexpr int rayleigh_stride = Space::dim + Space::rot + 2;

  /// This step's Rayleigh-quotient terms of one block: du = dt v (the velocity before the
  /// update: u moved by it since the last force evaluation) against the change of the
  /// unbalanced force since then (gravity cancels; damping is not in F). Fixed DOFs have v = 0.
  template <class Space, class K, class C, class T>
  static void rayleigh_terms(const K& k, const C& c, T dt, const T* F, const T* M, bool fresh,
                             double* r) {
    constexpr int D = Space::dim, R = Space::rot;
    double stiff = 0, mass = 0;
    for (int d = 0; d < D; ++d) {
      const double du = static_cast<double>(dt) * static_cast<double>(k.v[d]);
      stiff -= du * (static_cast<double>(F[d]) - r[d]);
      mass += static_cast<double>(c.mass) * du * du;
      r[d] = static_cast<double>(F[d]);
    }
    double dth[R];
    for (int q = 0; q < R; ++q) {
      dth[q] = static_cast<double>(dt) * static_cast<double>(k.w[q]);
      stiff -= dth[q] * (static_cast<double>(M[q]) - r[D + q]);
      r[D + q] = static_cast<double>(M[q]);
    }
    if constexpr (D == 2) {
      mass += static_cast<double>(c.inertia[0]) * dth[0] * dth[0];
    } else {
      const T* I = c.inertia; // xx yy zz xy xz yz
      mass += static_cast<double>(I[0]) * dth[0] * dth[0] +
              static_cast<double>(I[1]) * dth[1] * dth[1] +
              static_cast<double>(I[2]) * dth[2] * dth[2] +
              2 * (static_cast<double>(I[3]) * dth[0] * dth[1] +
                   static_cast<double>(I[4]) * dth[0] * dth[2] +
                   static_cast<double>(I[5]) * dth[1] * dth[2]);
    }
    if (fresh) { // no last force of this stage yet: this step only records it
      r[D + R] = r[D + R + 1] = 0;
      return;
    }
    r[D + R] += stiff;
    r[D + R + 1] += mass;
  }

  /// Sums the window's terms over the free blocks in index order (the same for any thread
  /// count), hands them to the damping and starts the next window.
  template <class Space, class Hot> void observe_window(const Hot& h, double* ray) {
    constexpr int S = rayleigh_stride<Space>, W = S - 2;
    double stiff = 0, mass = 0;
    for (int q = 0; q < h.n_free_blocks; ++q) {
      double* r = ray + static_cast<std::ptrdiff_t>(S) * h.free_blocks[q];
      stiff += r[W];
      mass += r[W + 1];
      r[W] = r[W + 1] = 0;
    }
    damping.observe(stiff, mass);
  }

  std::vector<double> diag_;
  std::vector<double> rayleigh_;
  int rayleigh_blocks_ = -1;
  bool fresh_ = true;               ///< the blocks' recorded forces are not of this stage yet
  int window_ = 0;                  ///< steps into the current Rayleigh window
  simd_isa isa_ = simd_isa::scalar; ///< what do_steps resolved `simd` to
  double last_ke_ = 0.0;
  bool reset_ = false;
};

} // namespace fdem
