// The contact-force kernel: for each active contact, the relative motion at its lump points from
// the two blocks' state, the contact law at each point, and the points' forces combined into one
// force and one moment (about the patch centroid) per contact before anything touches a block.
// Serial over a range of contacts; the stepper decides how ranges map to threads.
#pragma once

#include "fdem/blocks/space.hpp"
#include "fdem/contact/lanes.hpp"
#include "fdem/law/contact_law.hpp"
#include "fdem/law/point_context.hpp"

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#if defined(__GNUC__) || defined(__clang__)
#define FDEM_RESTRICT __restrict__
#define FDEM_INLINE inline __attribute__((always_inline))
#else
#define FDEM_RESTRICT
#define FDEM_INLINE inline
#endif

namespace fdem::detail {

/// Whether a law runs on the fast path: its slots' own `lanes` traits (point_context.hpp) say
/// their operations are the stock ones (linear normal, incremental shear, elastic or Mohr-Coulomb
/// strength, no damping or dashpot) and none needs the point's context. Those evaluate a
/// contact's points side by side, straight-line code the compiler can vectorise; it gives the
/// same result as the per-point law, which still handles every other point (and any other law).
template <class Law> using stock_law = runs_in_lanes<Law>;

/// The scalar type of X: X itself, or the element type of a lane group.
template <class X, class = void> struct scalar_of { using type = X; };
template <class X> struct scalar_of<X, std::enable_if_t<!std::is_arithmetic_v<X>>> {
  using type = std::remove_cv_t<std::remove_reference_t<decltype(std::declval<X&>()[0])>>;
};
template <class X> using T_of = typename scalar_of<X>::type;

/// x < 0 ? 0 : x, for a scalar or a lane group (in place: no vector passed by value).
template <class X> FDEM_INLINE void clamp_non_negative(X& x) {
  if constexpr (std::is_arithmetic_v<X>)
    x = x < X(0) ? X(0) : x;
  else
    lanes_clamp_non_negative(x);
}

/// The stock laws' fast path at a contact's P points, for one contact (X = T) or a lane group
/// of contacts (X a vector of T): normal forces fn, trial shear forces s from the stored ones
/// `fs0` and the shear velocities, and `special` (nonzero where a point is broken, torn off
/// (Eq. 4), slipping or at the limit: there the per-point law decides). `flags[k] &
/// point_broken` must be nonzero for a broken point. The operations of linear_normal,
/// incremental_shear and mohr_coulomb, in their order.
template <int P, int NS, class Strength, class Mat, class X, class F, class Fl, class M>
FDEM_INLINE void trial_points(const Mat& mat, const X* area, const X (&dun)[P],
                              const X (&dvs)[P][NS], const T_of<X>& dt, const F& fs0,
                              const Fl& flags, X (&fn)[P], X (&s)[P][NS], M& special) {
  for (int k = 0; k < P; ++k) {
    fn[k] = -mat.kn * area[k] * dun[k];
    const X kk = mat.ks * area[k] * dt;
    for (int q = 0; q < NS; ++q)
      s[k][q] = fs0[NS * k + q] - kk * dvs[k][q];
    if constexpr (Strength::can_fail) {
      // Bitwise ors, no branch per point; mag2 > fmax2 implies the limit test (fmax2 >= 0).
      X fmax = fn[k] * mat.tan_phi + mat.cohesion * area[k];
      clamp_non_negative(fmax);
      // 0 + s0^2 would be s0^2 bitwise (a square is never -0): start from it.
      X mag2 = s[k][0] * s[k][0];
      for (int q = 1; q < NS; ++q)
        mag2 += s[k][q] * s[k][q];
      const X fmax2 = fmax * fmax, zero{}, tension = -fn[k], tensile = mat.tensile * area[k],
              limit = fmax2 * T_of<X>(1 - 1e-9);
      if constexpr (std::is_arithmetic_v<X>) {
        // 0/1 ints in one expression, as 57ec6e0 had it: the compiler may branch on the last
        // point's limit test, fewer instructions than the lanes' masks below.
        special |= (flags[k] & static_cast<int>(point_broken)) |
                   static_cast<int>(tension > tensile) |
                   (static_cast<int>(mag2 > zero) & static_cast<int>(mag2 >= limit));
      } else {
        M torn, loaded, at_limit; // 0/-1 per lane
        lanes_greater(torn, tension, tensile);
        lanes_greater(loaded, mag2, zero);
        lanes_greater_equal(at_limit, mag2, limit);
        special |= (flags[k] & static_cast<int>(point_broken)) | torn | (loaded & at_limit);
      }
    }
  }
}

/// The dashpot slot on the fast path (points closed or bonded: none is broken there).
template <int P, int NS, class Law, class Mat, class X>
FDEM_INLINE void fast_dashpots(const Law& law, const Mat& mat, const X* area, const X (&dvn)[P],
                               const X (&dvs)[P][NS], X (&fn)[P], X (&fso)[P][NS]) {
  if constexpr (Law::damping_type::active) {
    const T_of<X> beta = static_cast<T_of<X>>(law.damping.beta);
    for (int k = 0; k < P; ++k) {
      const X b = beta * area[k];
      fn[k] -= b * mat.kn * dvn[k];
      for (int q = 0; q < NS; ++q)
        fso[k][q] -= b * mat.ks * dvs[k][q];
    }
  }
}

/// The law at a contact's P points from their relative motion (normal opening dun, normal and
/// shear velocities dvn, dvs): updates the stored shear forces `fs` and `flags`, returns the
/// forces on block j in the patch frame (fn, fso).
/// `ctx` (one per point) is read only by a law that needs_context.
template <int P, int NS, class Law, class T, class Ctx>
FDEM_INLINE void evaluate_points(const Law& law, const material_coeffs<T>& mat,
                                 const T* FDEM_RESTRICT area, const T (&dun)[P], const T (&dvn)[P],
                                 const T (&dvs)[P][NS], T dt, T* FDEM_RESTRICT fs,
                                 std::uint8_t* FDEM_RESTRICT flags, T (&fn)[P], T (&fso)[P][NS],
                                 const Ctx* ctx) {
  if constexpr (stock_law<Law>::value) {
    // Fast path: every point intact and strictly inside its yield surface (the common case).
    using Strength = typename Law::strength_type;
    T s[P][NS];
    int special = 0;
    trial_points<P, NS, Strength>(mat, area, dun, dvs, dt, fs, flags, fn, s, special);
    if (!special) {
      for (int k = 0; k < P; ++k) {
        for (int q = 0; q < NS; ++q) {
          fs[NS * k + q] = s[k][q];
          fso[k][q] = s[k][q];
        }
        if constexpr (Strength::can_fail)
          flags[k] = static_cast<std::uint8_t>(flags[k] & ~point_slipping);
      }
      fast_dashpots<P, NS>(law, mat, area, dvn, dvs, fn, fso);
      return;
    }
  }
  for (int k = 0; k < P; ++k) {
    if constexpr (needs_point_context<Law>::value)
      law.template operator()<NS>(mat, area[k], dun[k], dvn[k], dvs[k], dt, fs + NS * k, flags[k],
                                  fn[k], fso[k], ctx[k]);
    else
      law.template operator()<NS>(mat, area[k], dun[k], dvn[k], dvs[k], dt, fs + NS * k, flags[k],
                                  fn[k], fso[k]);
  }
  (void)ctx;
}

/// The context of contact c's P points for a law that needs it: positions from the patch frame
/// (initial geometry, as model::point_position) and the pore pressures (0 where none is set).
template <class Space, class Hot, class T>
FDEM_INLINE void point_contexts(const Hot& h, std::ptrdiff_t c, const T* n, const T* t1,
                                const T* oa, const T* ob,
                                lump_point_context<T, Space::dim> (&ctx)[Space::points]) {
  constexpr int D = Space::dim, P = Space::points;
  const T* p = h.p0 + D * c;
  for (int k = 0; k < P; ++k) {
    if constexpr (D == 2) {
      ctx[k].position[0] = p[0] + oa[k] * n[1];
      ctx[k].position[1] = p[1] - oa[k] * n[0];
    } else {
      const T t2[3] = {n[1] * t1[2] - n[2] * t1[1], n[2] * t1[0] - n[0] * t1[2],
                       n[0] * t1[1] - n[1] * t1[0]};
      for (int d = 0; d < 3; ++d)
        ctx[k].position[d] = p[d] + oa[k] * t1[d] + ob[k] * t2[d];
    }
    ctx[k].pore_pressure = h.pore ? h.pore[P * c + k] : T(0);
  }
}

/// Relative motion at a contact's lump points, for one contact or a lane group: from the two
/// blocks' state (anything with u, th, v, w, c), the patch frame (normal n, in 3D tangent t1),
/// centroid p and point offsets oa (ob), the points' normal opening dun, normal velocity dvn
/// and shear velocities dvs; in 3D also the second tangent t2 = n x t1.
template <class Space, class K, class X>
FDEM_INLINE void relative_motion(const K& ki, const K& kj, const X* n, const X* t1, const X* p,
                                 const X* oa, const X* ob, X (&t2)[3], X (&dun)[Space::points],
                                 X (&dvn)[Space::points], X (&dvs)[Space::points][Space::shear]) {
  constexpr int P = Space::points;
  if constexpr (Space::dim == 2) {
    const X ny = n[0], nz = n[1];
    const X ty = nz, tz = -ny; // e_x x t = n
    const X py = p[0], pz = p[1];
    const X riy = py - ki.c[0], riz = pz - ki.c[1];
    const X rjy = py - kj.c[0], rjz = pz - kj.c[1];
    // Displacement of the patch centroid on each block: u + th e_x x r = u + th (-r_z, r_y).
    const X duy = (kj.u[0] - kj.th[0] * rjz) - (ki.u[0] - ki.th[0] * riz);
    const X duz = (kj.u[1] + kj.th[0] * rjy) - (ki.u[1] + ki.th[0] * riy);
    const X dvy = (kj.v[0] - kj.w[0] * rjz) - (ki.v[0] - ki.w[0] * riz);
    const X dvz = (kj.v[1] + kj.w[0] * rjy) - (ki.v[1] + ki.w[0] * riy);
    const X dn = duy * ny + duz * nz, vn = dvy * ny + dvz * nz, vs = dvy * ty + dvz * tz;
    const X dth = kj.th[0] - ki.th[0], dw = kj.w[0] - ki.w[0];
    for (int k = 0; k < P; ++k) {
      dun[k] = dn + dth * oa[k];
      dvn[k] = vn + dw * oa[k];
      dvs[k][0] = vs;
    }
  } else {
    t2[0] = n[1] * t1[2] - n[2] * t1[1];
    t2[1] = n[2] * t1[0] - n[0] * t1[2];
    t2[2] = n[0] * t1[1] - n[1] * t1[0];
    const X ri[3] = {p[0] - ki.c[0], p[1] - ki.c[1], p[2] - ki.c[2]};
    const X rj[3] = {p[0] - kj.c[0], p[1] - kj.c[1], p[2] - kj.c[2]};
    X du[3], dv[3], dth[3], dw[3];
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
    // Into the patch frame (n, t1, t2).
#define FDEM_DOT(a, b) (a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
    const X un = FDEM_DOT(du, n), vn = FDEM_DOT(dv, n), vs1 = FDEM_DOT(dv, t1),
            vs2 = FDEM_DOT(dv, t2);
    const X w1 = FDEM_DOT(dth, t1), w2 = FDEM_DOT(dth, t2); // twist (about n) opens nothing
    const X rn = FDEM_DOT(dw, n), r1 = FDEM_DOT(dw, t1), r2 = FDEM_DOT(dw, t2);
#undef FDEM_DOT
    for (int k = 0; k < P; ++k) {
      const X a = oa[k], b = ob[k];
      // (w x d) for d = a t1 + b t2: normal w1 b - w2 a, t1 -wn b, t2 wn a.
      dun[k] = un + w1 * b - w2 * a;
      dvn[k] = vn + r1 * b - r2 * a;
      dvs[k][0] = vs1 - rn * b;
      dvs[k][1] = vs2 + rn * a;
    }
  }
}

/// The points' forces (patch frame) combined into one force f on block j (global axes) and its
/// moment mo about the patch centroid, for one contact or a lane group.
template <class Space, class X>
FDEM_INLINE void combine_points(const X* n, const X* t1, const X (&t2)[3], const X* oa, const X* ob,
                                const X (&fn)[Space::points],
                                const X (&fso)[Space::points][Space::shear], X (&f)[Space::dim],
                                X (&mo)[Space::rot]) {
  constexpr int P = Space::points;
  if constexpr (Space::dim == 2) {
    X fn_sum{}, fs_sum{}, m_sum{};
    for (int k = 0; k < P; ++k) {
      fn_sum += fn[k];
      fs_sum += fso[k][0];
      m_sum += oa[k] * fn[k];
    }
    const X ty = n[1], tz = -n[0];
    f[0] = fn_sum * n[0] + fs_sum * ty;
    f[1] = fn_sum * n[1] + fs_sum * tz;
    mo[0] = m_sum;
  } else {
    X Fn{}, F1{}, F2{}, Mn{}, M1{}, M2{};
    for (int k = 0; k < P; ++k) {
      const X a = oa[k], b = ob[k];
      Fn += fn[k];
      F1 += fso[k][0];
      F2 += fso[k][1];
      // d x F for d = (0, a, b), F = (fn, f1, f2) in (n, t1, t2).
      Mn += a * fso[k][1] - b * fso[k][0];
      M1 += b * fn[k];
      M2 -= a * fn[k];
    }
    for (int d = 0; d < 3; ++d) {
      f[d] = Fn * n[d] + F1 * t1[d] + F2 * t2[d];
      mo[d] = Mn * n[d] + M1 * t1[d] + M2 * t2[d];
    }
  }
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

/// Adds a contact's force f and moment mo (on block j, about p) to the sums of its blocks i and
/// j (states ki, kj) as `Scatter` says.
template <class Space, scatter Scatter, class Hot, class Kin, class T>
FDEM_INLINE void scatter_forces(const Hot& h, std::ptrdiff_t i, std::ptrdiff_t j, const Kin& ki,
                                const Kin& kj, const T* p, const T* f, const T* mo) {
  constexpr int D = Space::dim, W = Space::dim + Space::rot;
  if constexpr (Scatter != scatter::none) {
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

/// Contact c of the hot view `h` between blocks ki and kj: updates the points' shear forces and
/// flags, returns the force f on block j (global axes) and its moment mo about the patch centroid.
template <class Space, class Law, class Hot, class Kin, class T>
FDEM_INLINE void contact_force_of(const Hot& h, const Law& law, T dt, int c, const Kin& ki,
                                  const Kin& kj, T (&f)[Space::dim], T (&mo)[Space::rot]) {
  constexpr int D = Space::dim, P = Space::points, NS = Space::shear;
  const std::ptrdiff_t cc = c;
  // The frame in locals: the flags' byte stores may alias any array, so combine_points would
  // load it again through a pointer.
  T n[D], t1v[D];
  for (int d = 0; d < D; ++d) {
    n[d] = h.normal[D * cc + d];
    if constexpr (D == 3) t1v[d] = h.tangent[D * cc + d];
  }
  const T* t1 = D == 3 ? t1v : n;
  const T* FDEM_RESTRICT oa = h.off_a + cc * P;
  const T* FDEM_RESTRICT ob = D == 3 ? h.off_b + cc * P : oa;
  T t2[3], dun[P], dvn[P], dvs[P][NS], fn[P], fso[P][NS];
  relative_motion<Space>(ki, kj, n, t1, h.p0 + D * cc, oa, ob, t2, dun, dvn, dvs);
  if constexpr (needs_point_context<Law>::value) {
    lump_point_context<T, D> ctx[P];
    point_contexts<Space>(h, cc, n, t1, oa, ob, ctx);
    evaluate_points<P, NS>(law, h.materials[h.cmat[cc]], h.area + cc * P, dun, dvn, dvs, dt,
                           h.fs + cc * P * NS, h.flags + cc * P, fn, fso, ctx);
  } else {
    evaluate_points<P, NS>(law, h.materials[h.cmat[cc]], h.area + cc * P, dun, dvn, dvs, dt,
                           h.fs + cc * P * NS, h.flags + cc * P, fn, fso,
                           static_cast<const lump_point_context<T, D>*>(nullptr));
  }
  combine_points<Space>(n, t1, t2, oa, ob, fn, fso, f, mo);
}
template <class Space, class Law, class Hot, class T>
FDEM_INLINE void contact_force_of(const Hot& h, const Law& law, T dt, int c, T (&f)[Space::dim],
                                  T (&mo)[Space::rot]) {
  const std::ptrdiff_t cc = c;
  contact_force_of<Space>(h, law, dt, c, h.kin[h.ci[cc]], h.kin[h.cj[cc]], f, mo);
}

/// contact_force_of for contact c between blocks i and j, then, with `Out`, out_f[c] and
/// out_m[c] written, and the force and moment added to the blocks' sums as `Scatter` says.
template <class Space, scatter Scatter = scatter::none, bool Out = true, class Law, class Hot,
          class T>
FDEM_INLINE void contact_force(const Hot& h, const Law& law, T dt, int c, std::ptrdiff_t i,
                               std::ptrdiff_t j) {
  constexpr int D = Space::dim, R = Space::rot;
  const std::ptrdiff_t cc = c;
  const auto& ki = h.kin[i];
  const auto& kj = h.kin[j];
  T f[D], mo[R];
  contact_force_of<Space>(h, law, dt, c, ki, kj, f, mo);
  if constexpr (Out) {
    for (int d = 0; d < D; ++d)
      h.out_f[D * cc + d] = f[d];
    for (int r = 0; r < R; ++r)
      h.out_m[R * cc + r] = mo[r];
  }
  scatter_forces<Space, Scatter>(h, i, j, ki, kj, h.p0 + D * cc, f, mo);
}
template <class Space, scatter Scatter = scatter::none, bool Out = true, class Law, class Hot,
          class T>
FDEM_INLINE void contact_force(const Hot& h, const Law& law, T dt, int c) {
  contact_force<Space, Scatter, Out>(h, law, dt, c, h.ci[c], h.cj[c]);
}

#if FDEM_HAVE_LANES
/// `bit` in each of a contact's P flag bytes, as one little-endian word.
template <int P> constexpr std::uint32_t flag_bytes(std::uint8_t bit) {
  static_assert(P <= 4, "a contact's flags must fit one 32-bit word");
  std::uint32_t w = 0;
  for (int k = 0; k < P; ++k)
    w |= static_cast<std::uint32_t>(bit) << (8 * k);
  return w;
}

/// One block state per lane of a lane group.
template <class X, int D, int R> struct lane_kinematics { X u[D], th[R], v[D], w[R], c[D]; };

/// Each lane's block state, gathered from the blocks at element offsets idx (block index times
/// the state's size) of the packed state array kb.
template <int D, int R, class X, class T>
FDEM_INLINE void gather_kinematics(lane_kinematics<X, D, R>& k, const T* kb,
                                   const std::int32_t* idx) {
  for (int d = 0; d < D; ++d) {
    lanes_gather(k.u[d], kb + d, idx);
    lanes_gather(k.v[d], kb + D + R + d, idx);
    lanes_gather(k.c[d], kb + 2 * D + 2 * R + d, idx);
  }
  for (int r = 0; r < R; ++r) {
    lanes_gather(k.th[r], kb + D + r, idx);
    lanes_gather(k.w[r], kb + 2 * D + R + r, idx);
  }
}

/// Contacts cs[0, L) (L lanes of Isa for T) side by side on the stock laws' fast path, with the
/// scalar kernel's very operations in each lane. A lane whose contact has no special point gets
/// its shear forces and flags stored (with `Out` also out_f, out_m); every lane's force goes to
/// f[d * stride + l], its moment to mo[r * stride + l]. Returns the lanes with a special point
/// (bit l): nothing of theirs is stored, the caller runs the scalar kernel on them.
template <class Isa, class Space, bool Out, class Law, class Hot, class T>
FDEM_INLINE unsigned lanes_body(const Hot& h, const Law& law, T dt, const std::int32_t* cs, T* f,
                                T* mo, int stride) {
  using V = typename Isa::template vec<T>::type;
  using M = decltype(V{} < V{});
  using Strength = typename Law::strength_type;
  using Kin = std::remove_cv_t<std::remove_reference_t<decltype(h.kin[0])>>;
  constexpr int L = sizeof(V) / sizeof(T);
  constexpr int D = Space::dim, R = Space::rot, P = Space::points, NS = Space::shear;
  constexpr int KS = sizeof(Kin) / sizeof(T);
  static_assert(KS == 3 * D + 2 * R, "kinematics must be u, th, v, w, c, packed");
  static_assert(sizeof(material_coeffs<T>) == 5 * sizeof(T), "material_coeffs must be packed");
  alignas(64) std::int32_t ii[L], ij[L], iD[L], iP[L], iF[L], im[L];
  for (int l = 0; l < L; ++l) {
    const std::int32_t c = cs[l];
    ii[l] = h.ci[c] * KS;
    ij[l] = h.cj[c] * KS;
    iD[l] = c * D;
    iP[l] = c * P;
    iF[l] = c * (P * NS);
    im[l] = h.cmat[c] * 5;
  }
  lane_kinematics<V, D, R> ki, kj;
  const T* kb = reinterpret_cast<const T*>(h.kin);
  gather_kinematics(ki, kb, ii);
  gather_kinematics(kj, kb, ij);
  V n[3], t1[3], p[3], oa[P], ob[P], area[P], fs0[P * NS];
  for (int d = 0; d < D; ++d) {
    lanes_gather(n[d], h.normal + d, iD);
    lanes_gather(p[d], h.p0 + d, iD);
    if constexpr (D == 3) lanes_gather(t1[d], h.tangent + d, iD);
  }
  for (int k = 0; k < P; ++k) {
    lanes_gather(oa[k], h.off_a + k, iP);
    if constexpr (D == 3) lanes_gather(ob[k], h.off_b + k, iP);
    lanes_gather(area[k], h.area + k, iP);
  }
  for (int q = 0; q < P * NS; ++q)
    lanes_gather(fs0[q], h.fs + q, iF);
  material_coeffs<V> mat;
  const T* mb = reinterpret_cast<const T*>(h.materials);
  lanes_gather(mat.kn, mb + 0, im);
  lanes_gather(mat.ks, mb + 1, im);
  lanes_gather(mat.tan_phi, mb + 2, im);
  lanes_gather(mat.cohesion, mb + 3, im);
  lanes_gather(mat.tensile, mb + 4, im);
  // Flags: one word per contact (its P bytes); a lane is special wherever a point is broken.
  std::uint32_t words[L];
  M broken{};
  for (int l = 0; l < L; ++l) {
    words[l] = 0;
    __builtin_memcpy(&words[l], h.flags + static_cast<std::ptrdiff_t>(cs[l]) * P, P);
    broken[l] = static_cast<int>((words[l] & flag_bytes<P>(point_broken)) != 0);
  }
  M flags[P];
  for (int k = 0; k < P; ++k)
    flags[k] = broken;
  const V* t1v = D == 3 ? t1 : n;
  const V* obv = D == 3 ? ob : oa;
  V t2[3], dun[P], dvn[P], dvs[P][NS], fn[P], s[P][NS], fso[P][NS];
  relative_motion<Space>(ki, kj, n, t1v, p, oa, obv, t2, dun, dvn, dvs);
  M special{};
  trial_points<P, NS, Strength>(mat, area, dun, dvs, dt, fs0, flags, fn, s, special);
  for (int k = 0; k < P; ++k)
    for (int q = 0; q < NS; ++q)
      fso[k][q] = s[k][q];
  fast_dashpots<P, NS>(law, mat, area, dvn, dvs, fn, fso);
  V fv[D], mv[R];
  combine_points<Space>(n, t1v, t2, oa, obv, fn, fso, fv, mv);
  for (int d = 0; d < D; ++d)
    __builtin_memcpy(f + d * stride, &fv[d], sizeof(V));
  for (int r = 0; r < R; ++r)
    __builtin_memcpy(mo + r * stride, &mv[r], sizeof(V));
  unsigned sp = 0;
  for (int l = 0; l < L; ++l)
    sp |= static_cast<unsigned>(special[l] != 0) << l;
  for (int l = 0; l < L; ++l) {
    if (sp >> l & 1u) continue;
    const std::ptrdiff_t c = cs[l];
    for (int k = 0; k < P; ++k)
      for (int q = 0; q < NS; ++q)
        h.fs[c * P * NS + NS * k + q] = s[k][q][l];
    if constexpr (Strength::can_fail) {
      // Clear the slipping bits (the fast path's points are inside the yield surface).
      const std::uint32_t slip = flag_bytes<P>(point_slipping);
      if (words[l] & slip) {
        const std::uint32_t w = words[l] & ~slip;
        __builtin_memcpy(h.flags + c * P, &w, P);
      }
    }
    if constexpr (Out) {
      for (int d = 0; d < D; ++d)
        h.out_f[D * c + d] = fv[d][l];
      for (int r = 0; r < R; ++r)
        h.out_m[R * c + r] = mv[r][l];
    }
  }
  return sp;
}

/// lanes_body compiled for AVX2.
template <class Space, bool Out, class Law, class Hot, class T>
FDEM_LANES_AVX2 unsigned lanes_avx2(const Hot& h, const Law& law, T dt, const std::int32_t* cs,
                                    T* f, T* mo, int stride) {
  return lanes_body<isa_avx2, Space, Out>(h, law, dt, cs, f, mo, stride);
}

/// lanes_body compiled for AVX-512.
template <class Space, bool Out, class Law, class Hot, class T>
FDEM_LANES_AVX512 unsigned lanes_avx512(const Hot& h, const Law& law, T dt, const std::int32_t* cs,
                                        T* f, T* mo, int stride) {
  return lanes_body<isa_avx512, Space, Out>(h, law, dt, cs, f, mo, stride);
}

/// Contacts cs[0, n) in lane groups of `isa` (avx2 or avx512; cs must have room to pad the last
/// group), those with a special point by the scalar kernel: force of cs[k] to f[d * stride + k],
/// moment to mo[r * stride + k], with `Out` also to out_f, out_m.
template <class Space, bool Out, class Law, class Hot, class T>
inline void lanes_contacts(simd_isa isa, const Hot& h, const Law& law, T dt, std::int32_t* cs,
                           int n, T* f, T* mo, int stride) {
  constexpr int D = Space::dim, R = Space::rot;
  const int L = static_cast<int>((isa == simd_isa::avx512 ? 64 : 32) / sizeof(T));
  for (int k = n; k % L != 0; ++k)
    cs[k] = cs[n - 1]; // a repeat computes the same values: harmless, and never stored twice
  for (int g = 0; g < n; g += L) {
    unsigned sp = isa == simd_isa::avx512
                      ? lanes_avx512<Space, Out>(h, law, dt, cs + g, f + g, mo + g, stride)
                      : lanes_avx2<Space, Out>(h, law, dt, cs + g, f + g, mo + g, stride);
    if (n - g < L) sp &= (1u << (n - g)) - 1;
    while (sp) {
      const int k = g + __builtin_ctz(sp);
      sp &= sp - 1;
      T fk[D], mk[R];
      contact_force_of<Space>(h, law, dt, cs[k], fk, mk);
      const std::ptrdiff_t c = cs[k];
      for (int d = 0; d < D; ++d) {
        f[d * stride + k] = fk[d];
        if constexpr (Out) h.out_f[D * c + d] = fk[d];
      }
      for (int r = 0; r < R; ++r) {
        mo[r * stride + k] = mk[r];
        if constexpr (Out) h.out_m[R * c + r] = mk[r];
      }
    }
  }
}

/// Contacts per window of the lane sweeps (a multiple of every lane count).
constexpr int lanes_window = 64;

/// contacts_sweep (below) with the contacts computed in lane groups of `isa`: bitwise the same
/// sums, each block's contacts still added in ascending order.
template <class Space, bool Out, class Law, class Hot, class T>
inline void contacts_sweep_lanes(simd_isa isa, const Hot& h, const Law& law, T dt, int begin,
                                 int end, int limit) {
  constexpr int D = Space::dim, R = Space::rot, W = lanes_window;
  const Hot hv = h;
  const Law lw = law;
  alignas(64) std::int32_t cs[W];
  alignas(64) T f[D * W], mo[R * W];
  for (int q0 = begin; q0 < end; q0 += W) {
    const int q1 = q0 + W < end ? q0 + W : end;
    int n = 0;
    for (int q = q0; q < q1; ++q) {
      const int c = hv.active_contacts[q];
      const int i = hv.ci[c], j = hv.cj[c];
      if ((i > j ? i : j) < limit) cs[n++] = c;
    }
    if (n > 0) lanes_contacts<Space, Out>(isa, hv, lw, dt, cs, n, f, mo, W);
    int k = 0;
    for (int q = q0; q < q1; ++q) {
      const int c = hv.active_contacts[q];
      const std::ptrdiff_t i = hv.ci[c], j = hv.cj[c];
      if ((i > j ? i : j) < limit) {
        T fk[D], mk[R];
        for (int d = 0; d < D; ++d)
          fk[d] = f[d * W + k];
        for (int r = 0; r < R; ++r)
          mk[r] = mo[r * W + k];
        scatter_forces<Space, scatter::both>(hv, i, j, hv.kin[i], hv.kin[j],
                                             hv.p0 + D * static_cast<std::ptrdiff_t>(c), fk, mk);
        ++k;
      } else {
        scatter_to_earlier<Space>(hv, c);
      }
    }
  }
}

/// contact_forces (below) in lane groups of `isa`.
template <class Space, class Law, class Hot, class T>
inline void contact_forces_lanes(simd_isa isa, const Hot& h, const Law& law, T dt, int begin,
                                 int end) {
  constexpr int D = Space::dim, R = Space::rot, W = lanes_window;
  const Hot hv = h;
  const Law lw = law;
  alignas(64) std::int32_t cs[W];
  alignas(64) T f[D * W], mo[R * W];
  for (int q0 = begin; q0 < end; q0 += W) {
    const int n = q0 + W < end ? W : end - q0;
    for (int k = 0; k < n; ++k)
      cs[k] = hv.active_contacts[q0 + k];
    lanes_contacts<Space, true>(isa, hv, lw, dt, cs, n, f, mo, W);
  }
}
#endif

/// Whether the stepper may run law `Law` in lanes of `isa`: the law's `lanes` trait (see
/// stock_law), never a law that needs the point's context.
template <class Law> constexpr bool lanes_for_law = FDEM_HAVE_LANES&& stock_law<Law>::value;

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
    const std::ptrdiff_t i = hv.ci[c], j = hv.cj[c];
    if ((i > j ? i : j) < limit)
      contact_force<Space, scatter::both, Out>(hv, lw, dt, c, i, j);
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
    const std::ptrdiff_t i = hv.ci[c], j = hv.cj[c];
    if ((i > j ? i : j) >= limit) contact_force<Space, scatter::later>(hv, lw, dt, c, i, j);
  }
}

/// contacts_sweep in lane groups of `isa` where the law and build allow it, else scalar.
template <class Space, bool Out, class Law, class Hot, class T>
inline void contacts_sweep_isa(simd_isa isa, const Hot& h, const Law& law, T dt, int begin, int end,
                               int limit) {
#if FDEM_HAVE_LANES
  if constexpr (lanes_for_law<Law>) {
    if (isa != simd_isa::scalar)
      return contacts_sweep_lanes<Space, Out>(isa, h, law, dt, begin, end, limit);
  }
#endif
  (void)isa;
  contacts_sweep<Space, Out>(h, law, dt, begin, end, limit);
}

/// contact_forces in lane groups of `isa` where the law and build allow it, else scalar.
template <class Space, class Law, class Hot, class T>
inline void contact_forces_isa(simd_isa isa, const Hot& h, const Law& law, T dt, int begin,
                               int end) {
#if FDEM_HAVE_LANES
  if constexpr (lanes_for_law<Law>) {
    if (isa != simd_isa::scalar) return contact_forces_lanes<Space>(isa, h, law, dt, begin, end);
  }
#endif
  (void)isa;
  contact_forces<Space>(h, law, dt, begin, end);
}

} // namespace fdem::detail
