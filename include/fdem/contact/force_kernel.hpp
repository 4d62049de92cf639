// The contact-force kernel: for each active contact, the relative motion at its lump points from
// the two blocks' state, the contact law at each point, and the points' forces combined into one
// force and one moment (about the patch centroid) per contact before anything touches a block.
// Serial over a range of contacts; the stepper decides how ranges map to threads.
#pragma once

#include "fdem/blocks/space.hpp"

#include <cstdint>

namespace fdem::detail {

/// Contact forces for active contacts [begin, end) of the hot view `h`; writes out_f (force on
/// block j, global axes) and out_m (moment on block j about the patch centroid).
template <class Space, class Law, class Hot, class T>
inline void contact_forces(const Hot& h, const Law& law, T dt, int begin, int end) {
  constexpr int P = Space::points;
  for (int q = begin; q < end; ++q) {
    const int c = h.active_contacts[q];
    const auto& ki = h.kin[h.ci[c]];
    const auto& kj = h.kin[h.cj[c]];
    const auto& mat = h.materials[h.cmat[c]];
    const T* area = h.area + static_cast<std::ptrdiff_t>(c) * P;
    const T* oa = h.off_a + static_cast<std::ptrdiff_t>(c) * P;
    T* fs = h.fs + static_cast<std::ptrdiff_t>(c) * P * Space::shear;
    std::uint8_t* flags = h.flags + static_cast<std::ptrdiff_t>(c) * P;
    if constexpr (Space::dim == 2) {
      const T ny = h.normal[2 * c], nz = h.normal[2 * c + 1];
      const T ty = nz, tz = -ny; // e_x x t = n
      const T py = h.p0[2 * c], pz = h.p0[2 * c + 1];
      const T riy = py - ki.c[0], riz = pz - ki.c[1];
      const T rjy = py - kj.c[0], rjz = pz - kj.c[1];
      // Displacement of the patch centroid on each block: u + th e_x x r = u + th (-r_z, r_y).
      const T duy = (kj.u[0] - kj.th[0] * rjz) - (ki.u[0] - ki.th[0] * riz);
      const T duz = (kj.u[1] + kj.th[0] * rjy) - (ki.u[1] + ki.th[0] * riy);
      const T dvy = (kj.v[0] - kj.w[0] * rjz) - (ki.v[0] - ki.w[0] * riz);
      const T dvz = (kj.v[1] + kj.w[0] * rjy) - (ki.v[1] + ki.w[0] * riy);
      const T dn = duy * ny + duz * nz, vn = dvy * ny + dvz * nz, vs = dvy * ty + dvz * tz;
      const T dth = kj.th[0] - ki.th[0], dw = kj.w[0] - ki.w[0];
      T fn_sum = 0, fs_sum = 0, m_sum = 0;
      for (int k = 0; k < P; ++k) {
        const T a = oa[k];
        const T dvs[1] = {vs};
        T fn, fsk[1];
        law.template operator()<1>(mat, area[k], dn + dth * a, vn + dw * a, dvs, dt, fs + k,
                                   flags[k], fn, fsk);
        fn_sum += fn;
        fs_sum += fsk[0];
        m_sum += a * fn;
      }
      h.out_f[2 * c] = fn_sum * ny + fs_sum * ty;
      h.out_f[2 * c + 1] = fn_sum * nz + fs_sum * tz;
      h.out_m[c] = m_sum;
    } else {
      const T* n = h.normal + 3 * c;
      const T* t1 = h.tangent + 3 * c;
      const T t2[3] = {n[1] * t1[2] - n[2] * t1[1], n[2] * t1[0] - n[0] * t1[2],
                       n[0] * t1[1] - n[1] * t1[0]};
      const T* p = h.p0 + 3 * c;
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
      const T* ob = h.off_b + static_cast<std::ptrdiff_t>(c) * P;
      T Fn = 0, F1 = 0, F2 = 0, Mn = 0, M1 = 0, M2 = 0;
      for (int k = 0; k < P; ++k) {
        const T a = oa[k], b = ob[k];
        // (w x d) for d = a t1 + b t2: normal w1 b - w2 a, t1 -wn b, t2 wn a.
        const T dvs[2] = {vs1 - rn * b, vs2 + rn * a};
        T fn, fsk[2];
        law.template operator()<2>(mat, area[k], un + w1 * b - w2 * a, vn + r1 * b - r2 * a, dvs,
                                   dt, fs + 2 * k, flags[k], fn, fsk);
        Fn += fn;
        F1 += fsk[0];
        F2 += fsk[1];
        // d x F for d = (0, a, b), F = (fn, f1, f2) in (n, t1, t2).
        Mn += a * fsk[1] - b * fsk[0];
        M1 += b * fn;
        M2 -= a * fn;
      }
      T* of = h.out_f + 3 * c;
      T* om = h.out_m + 3 * c;
      for (int d = 0; d < 3; ++d) {
        of[d] = Fn * n[d] + F1 * t1[d] + F2 * t2[d];
        om[d] = Mn * n[d] + M1 * t1[d] + M2 * t2[d];
      }
    }
  }
}

} // namespace fdem::detail
