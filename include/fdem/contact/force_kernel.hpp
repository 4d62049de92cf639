// The contact-force kernel: for each active contact, the relative motion at its lump points from
// the two blocks' state, the contact law at each point, and the points' forces combined into one
// force and one moment (about the patch centroid) per contact before anything touches a block.
// Serial over a range of contacts; the stepper decides how ranges map to threads.
#pragma once

#include "fdem/blocks/space.hpp"
#include "fdem/law/contact_law.hpp"

#include <cstddef>
#include <cstdint>
#include <type_traits>

#if defined(__GNUC__) || defined(__clang__)
#define FDEM_RESTRICT __restrict__
#define FDEM_INLINE inline __attribute__((always_inline))
#else
#define FDEM_RESTRICT
#define FDEM_INLINE inline
#endif

namespace fdem::detail {

/// Whether a law is built from the stock slots (linear normal, incremental shear, elastic or
/// Mohr-Coulomb strength, no damping or dashpot). Those get a fast path that evaluates a
/// contact's points side by side, straight-line code the compiler can vectorise; it gives the
/// same result as the per-point law, which still handles every other point (and any other law).
template <class Law> struct stock_law : std::false_type {};
template <class Strength, class Damping>
struct stock_law<contact_law<Strength, Damping, linear_normal, incremental_shear>>
    : std::bool_constant<(
          std::is_same_v<Strength, elastic> ||
          std::is_same_v<Strength, mohr_coulomb<keep_cohesion>> ||
          std::is_same_v<
              Strength,
              mohr_coulomb<drop_cohesion>>)&&(std::is_same_v<Damping, no_contact_damping> ||
                                              std::is_same_v<Damping, contact_dashpot>)> {};

/// The law at a contact's P points from their relative motion (normal opening dun, normal and
/// shear velocities dvn, dvs): updates the stored shear forces `fs` and `flags`, returns the
/// forces on block j in the patch frame (fn, fso).
template <int P, int NS, class Law, class T>
FDEM_INLINE void evaluate_points(const Law& law, const material_coeffs<T>& mat,
                                 const T* FDEM_RESTRICT area, const T (&dun)[P], const T (&dvn)[P],
                                 const T (&dvs)[P][NS], T dt, T* FDEM_RESTRICT fs,
                                 std::uint8_t* FDEM_RESTRICT flags, T (&fn)[P], T (&fso)[P][NS]) {
  if constexpr (stock_law<Law>::value) {
    // Fast path: every point intact and strictly inside its yield surface (the common case),
    // computed with the very operations of linear_normal, incremental_shear and mohr_coulomb.
    using Strength = typename Law::strength_type;
    T s[P][NS];
    int special = 0;
    for (int k = 0; k < P; ++k) {
      fn[k] = -mat.kn * area[k] * dun[k];
      const T kk = mat.ks * area[k] * dt;
      for (int q = 0; q < NS; ++q)
        s[k][q] = fs[NS * k + q] - kk * dvs[k][q];
      if constexpr (Strength::can_fail) {
        // Broken, torn off (Eq. 4), slipping or at the limit (mag2 > fmax2 implies the limit
        // test, as fmax2 >= 0): the per-point law decides. Bitwise ors, no branch per point.
        T fmax = fn[k] * mat.tan_phi + mat.cohesion * area[k];
        fmax = fmax < T(0) ? T(0) : fmax;
        T mag2 = T(0);
        for (int q = 0; q < NS; ++q)
          mag2 += s[k][q] * s[k][q];
        const T fmax2 = fmax * fmax;
        special |= (flags[k] & point_broken) | static_cast<int>(-fn[k] > mat.tensile * area[k]) |
                   (static_cast<int>(mag2 > T(0)) & static_cast<int>(mag2 >= fmax2 * T(1 - 1e-9)));
      }
    }
    if (!special) {
      for (int k = 0; k < P; ++k) {
        for (int q = 0; q < NS; ++q) {
          fs[NS * k + q] = s[k][q];
          fso[k][q] = s[k][q];
        }
        if constexpr (Strength::can_fail)
          flags[k] = static_cast<std::uint8_t>(flags[k] & ~point_slipping);
      }
      if constexpr (Law::damping_type::active) {
        const T beta = static_cast<T>(law.damping.beta);
        for (int k = 0; k < P; ++k) {
          const T b = beta * area[k];
          fn[k] -= b * mat.kn * dvn[k];
          for (int q = 0; q < NS; ++q)
            fso[k][q] -= b * mat.ks * dvs[k][q];
        }
      }
      return;
    }
  }
  for (int k = 0; k < P; ++k)
    law.template operator()<NS>(mat, area[k], dun[k], dvn[k], dvs[k], dt, fs + NS * k, flags[k],
                                fn[k], fso[k]);
}

/// Where contact_force adds the contact's force and moment (about each block's centroid) into
/// the blocks' sums `h.acc`: nowhere, both blocks, or only the later block (larger index).
enum class scatter { none, both, later };

/// Adds force f and moment mo (about the patch centroid p) on block j of a contact to the sum of
/// block b, with sign sgn (-1 for block i): F += sgn f, M += sgn (mo + (p - c_b) x f). The
/// sum order is each block's contacts in ascending order, whatever the thread count.
template <int D, class T, class Kin>
FDEM_INLINE void add_to_block(T* FDEM_RESTRICT acc, const Kin& k, T sgn, const T* p, const T* f,
                              const T* mo) {
  if constexpr (D == 2) {
    const T ry = p[0] - k.c[0], rz = p[1] - k.c[1];
    acc[0] += sgn * f[0];
    acc[1] += sgn * f[1];
    acc[2] += sgn * (mo[0] + ry * f[1] - rz * f[0]);
  } else {
    const T r0 = p[0] - k.c[0], r1 = p[1] - k.c[1], r2 = p[2] - k.c[2];
    acc[0] += sgn * f[0];
    acc[1] += sgn * f[1];
    acc[2] += sgn * f[2];
    acc[3] += sgn * (mo[0] + r1 * f[2] - r2 * f[1]);
    acc[4] += sgn * (mo[1] + r2 * f[0] - r0 * f[2]);
    acc[5] += sgn * (mo[2] + r0 * f[1] - r1 * f[0]);
  }
}

template <class Space, scatter Scatter, class Hot, class Kin, class T>
FDEM_INLINE void scatter_forces(const Hot& h, int c, const Kin& ki, const Kin& kj, const T* p,
                                const T* f, const T* mo) {
  constexpr int D = Space::dim, W = Space::dim + Space::rot;
  if constexpr (Scatter != scatter::none) {
    const std::ptrdiff_t i = h.ci[c], j = h.cj[c];
    if (Scatter == scatter::both || i > j) add_to_block<D>(h.acc + i * W, ki, T(-1), p, f, mo);
    if (Scatter == scatter::both || j > i) add_to_block<D>(h.acc + j * W, kj, T(1), p, f, mo);
  }
}

/// Adds contact c's stored force and moment to the sum of its earlier block (the half of a
/// contact that scatter::later left out).
template <class Space, class Hot> FDEM_INLINE void scatter_to_earlier(const Hot& h, int c) {
  constexpr int D = Space::dim, R = Space::rot, W = D + R;
  const std::ptrdiff_t i = h.ci[c], j = h.cj[c], cc = c;
  const std::ptrdiff_t b = i < j ? i : j;
  using T = std::remove_pointer_t<decltype(h.out_f)>;
  add_to_block<D>(h.acc + b * W, h.kin[b], b == i ? T(-1) : T(1), h.p0 + D * cc, h.out_f + D * cc,
                  h.out_m + R * cc);
}

/// Contact c of the hot view `h`: updates the points' shear forces and flags, adds the forces to
/// the blocks' sums as `Scatter` says and, with `Out`, writes out_f[c] (force on block j, global
/// axes) and out_m[c] (moment on block j about the patch centroid).
template <class Space, scatter Scatter = scatter::none, bool Out = true, class Law, class Hot,
          class T>
FDEM_INLINE void contact_force(const Hot& h, const Law& law, T dt, int c) {
  constexpr int P = Space::points, NS = Space::shear;
  const std::ptrdiff_t cc = c;
  const auto& ki = h.kin[h.ci[cc]];
  const auto& kj = h.kin[h.cj[cc]];
  const auto& mat = h.materials[h.cmat[cc]];
  const T* FDEM_RESTRICT area = h.area + cc * P;
  const T* FDEM_RESTRICT oa = h.off_a + cc * P;
  T* FDEM_RESTRICT fs = h.fs + cc * P * NS;
  std::uint8_t* FDEM_RESTRICT flags = h.flags + cc * P;
  T dun[P], dvn[P], dvs[P][NS], fn[P], fso[P][NS];
  if constexpr (Space::dim == 2) {
    const T ny = h.normal[2 * cc], nz = h.normal[2 * cc + 1];
    const T ty = nz, tz = -ny; // e_x x t = n
    const T py = h.p0[2 * cc], pz = h.p0[2 * cc + 1];
    const T riy = py - ki.c[0], riz = pz - ki.c[1];
    const T rjy = py - kj.c[0], rjz = pz - kj.c[1];
    // Displacement of the patch centroid on each block: u + th e_x x r = u + th (-r_z, r_y).
    const T duy = (kj.u[0] - kj.th[0] * rjz) - (ki.u[0] - ki.th[0] * riz);
    const T duz = (kj.u[1] + kj.th[0] * rjy) - (ki.u[1] + ki.th[0] * riy);
    const T dvy = (kj.v[0] - kj.w[0] * rjz) - (ki.v[0] - ki.w[0] * riz);
    const T dvz = (kj.v[1] + kj.w[0] * rjy) - (ki.v[1] + ki.w[0] * riy);
    const T dn = duy * ny + duz * nz, vn = dvy * ny + dvz * nz, vs = dvy * ty + dvz * tz;
    const T dth = kj.th[0] - ki.th[0], dw = kj.w[0] - ki.w[0];
    for (int k = 0; k < P; ++k) {
      dun[k] = dn + dth * oa[k];
      dvn[k] = vn + dw * oa[k];
      dvs[k][0] = vs;
    }
    evaluate_points<P, NS>(law, mat, area, dun, dvn, dvs, dt, fs, flags, fn, fso);
    T fn_sum = 0, fs_sum = 0, m_sum = 0;
    for (int k = 0; k < P; ++k) {
      fn_sum += fn[k];
      fs_sum += fso[k][0];
      m_sum += oa[k] * fn[k];
    }
    const T f[2] = {fn_sum * ny + fs_sum * ty, fn_sum * nz + fs_sum * tz};
    if constexpr (Out) {
      h.out_f[2 * cc] = f[0];
      h.out_f[2 * cc + 1] = f[1];
      h.out_m[cc] = m_sum;
    }
    scatter_forces<Space, Scatter>(h, c, ki, kj, h.p0 + 2 * cc, f, &m_sum);
  } else {
    const T* FDEM_RESTRICT n = h.normal + 3 * cc;
    const T* FDEM_RESTRICT t1 = h.tangent + 3 * cc;
    const T t2[3] = {n[1] * t1[2] - n[2] * t1[1], n[2] * t1[0] - n[0] * t1[2],
                     n[0] * t1[1] - n[1] * t1[0]};
    const T* FDEM_RESTRICT p = h.p0 + 3 * cc;
    const T ri[3] = {p[0] - ki.c[0], p[1] - ki.c[1], p[2] - ki.c[2]};
    const T rj[3] = {p[0] - kj.c[0], p[1] - kj.c[1], p[2] - kj.c[2]};
    T du[3], dv[3], dth[3], dw[3];
    // u + th x r on each block, relative j - i.
    du[0] = (kj.u[0] + kj.th[1] * rj[2] - kj.th[2] * rj[1]) -
            (ki.u[0] + ki.th[1] * ri[2] - ki.th[2] * ri[1]);
    du[1] = (kj.u[1] + kj.th[2] * rj[0] - kj.th[0] * rj[2]) -
            (ki.u[1] + ki.th[2] * ri[0] - ki.th[0] * ri[2]);
    du[2] = (kj.u[2] + kj.th[0] * rj[1] - kj.th[1] * rj[0]) -
            (ki.u[2] + ki.th[0] * ri[1] - ki.th[1] * ri[0]);
    dv[0] = (kj.v[0] + kj.w[1] * rj[2] - kj.w[2] * rj[1]) -
            (ki.v[0] + ki.w[1] * ri[2] - ki.w[2] * ri[1]);
    dv[1] = (kj.v[1] + kj.w[2] * rj[0] - kj.w[0] * rj[2]) -
            (ki.v[1] + ki.w[2] * ri[0] - ki.w[0] * ri[2]);
    dv[2] = (kj.v[2] + kj.w[0] * rj[1] - kj.w[1] * rj[0]) -
            (ki.v[2] + ki.w[0] * ri[1] - ki.w[1] * ri[0]);
    for (int d = 0; d < 3; ++d) {
      dth[d] = kj.th[d] - ki.th[d];
      dw[d] = kj.w[d] - ki.w[d];
    }
    auto dot = [](const T* a, const T* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    // Into the patch frame (n, t1, t2).
    const T un = dot(du, n), vn = dot(dv, n), vs1 = dot(dv, t1), vs2 = dot(dv, t2);
    const T w1 = dot(dth, t1), w2 = dot(dth, t2); // twist (about n) opens nothing
    const T rn = dot(dw, n), r1 = dot(dw, t1), r2 = dot(dw, t2);
    const T* FDEM_RESTRICT ob = h.off_b + cc * P;
    for (int k = 0; k < P; ++k) {
      const T a = oa[k], b = ob[k];
      // (w x d) for d = a t1 + b t2: normal w1 b - w2 a, t1 -wn b, t2 wn a.
      dun[k] = un + w1 * b - w2 * a;
      dvn[k] = vn + r1 * b - r2 * a;
      dvs[k][0] = vs1 - rn * b;
      dvs[k][1] = vs2 + rn * a;
    }
    evaluate_points<P, NS>(law, mat, area, dun, dvn, dvs, dt, fs, flags, fn, fso);
    T Fn = 0, F1 = 0, F2 = 0, Mn = 0, M1 = 0, M2 = 0;
    for (int k = 0; k < P; ++k) {
      const T a = oa[k], b = ob[k];
      Fn += fn[k];
      F1 += fso[k][0];
      F2 += fso[k][1];
      // d x F for d = (0, a, b), F = (fn, f1, f2) in (n, t1, t2).
      Mn += a * fso[k][1] - b * fso[k][0];
      M1 += b * fn[k];
      M2 -= a * fn[k];
    }
    T f[3], mo[3];
    for (int d = 0; d < 3; ++d) {
      f[d] = Fn * n[d] + F1 * t1[d] + F2 * t2[d];
      mo[d] = Mn * n[d] + M1 * t1[d] + M2 * t2[d];
    }
    if constexpr (Out) {
      T* FDEM_RESTRICT of = h.out_f + 3 * cc;
      T* FDEM_RESTRICT om = h.out_m + 3 * cc;
      for (int d = 0; d < 3; ++d) {
        of[d] = f[d];
        om[d] = mo[d];
      }
    }
    scatter_forces<Space, Scatter>(h, c, ki, kj, p, f, mo);
  }
}

/// Contact forces for active contacts [begin, end) of the hot view `h` (see contact_force).
template <class Space, class Law, class Hot, class T>
inline void contact_forces(const Hot& h, const Law& law, T dt, int begin, int end) {
  // Local copies: stores to the flags (bytes) may alias anything in memory, but not these.
  const Hot hv = h;
  const Law lw = law;
  for (int q = begin; q < end; ++q)
    contact_force<Space>(hv, lw, dt, hv.active_contacts[q]);
}

/// The stepper's sweep over active contacts [begin, end), each added to both blocks' sums (and,
/// with `Out`, written to out_f and out_m: the stepper asks for it in the last step of a call).
/// Contacts whose later block is at or past `limit` were computed earlier (contacts_reaching,
/// which always writes them out): only their earlier block's half is added here.
template <class Space, bool Out, class Law, class Hot, class T>
inline void contacts_sweep(const Hot& h, const Law& law, T dt, int begin, int end, int limit) {
  const Hot hv = h;
  const Law lw = law;
  for (int q = begin; q < end; ++q) {
    const int c = hv.active_contacts[q];
    const int i = hv.ci[c], j = hv.cj[c];
    if ((i > j ? i : j) < limit)
      contact_force<Space, scatter::both, Out>(hv, lw, dt, c);
    else
      scatter_to_earlier<Space>(hv, c);
  }
}

/// Active contacts [begin, end) whose later block is at or past `limit`: computed, and added to
/// the later block's sum only (the stepper's phase A, before the next share moves its blocks).
template <class Space, class Law, class Hot, class T>
inline void contacts_reaching(const Hot& h, const Law& law, T dt, int begin, int end, int limit) {
  const Hot hv = h;
  const Law lw = law;
  for (int q = begin; q < end; ++q) {
    const int c = hv.active_contacts[q];
    const int i = hv.ci[c], j = hv.cj[c];
    if ((i > j ? i : j) >= limit) contact_force<Space, scatter::later>(hv, lw, dt, c);
  }
}

} // namespace fdem::detail
