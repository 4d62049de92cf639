// The reinforcement kernel: each live link's force from the state at the start of the step (its
// two points' relative motion, incremental springs capped at the capacity), into the link's own
// slot; and each block's sum of its links in ascending link order, when the block is integrated.
#pragma once

#include "fdem/blocks/space.hpp"
#include "fdem/reinforcement/links.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace fdem::detail {

/// The stepper's view of the links: definitions, state, this step's moments and each block's
/// list (entries 2 link + side, side 1 = the block is bj, ascending).
template <class T> struct links_hot {
  const std::int32_t *bi, *bj;
  const std::uint8_t* kind;
  const T *pi, *pj, *axis, *ka, *ks, *cap_a, *cap_s;
  T* force;
  T* moment; ///< per link: the moment on bi (R), then on bj (R), about their centroids
  std::uint8_t* flags;
  const std::int32_t *live, *offset, *entry;
  int n_live = 0;
};

/// Link l's force from the blocks' state `kin` (u, th, v, w, c), over a step dt.
template <class Space, class Kin, class T>
inline void link_force(const links_hot<T>& h, const Kin* kin, int l, T dt) {
  constexpr int D = Space::dim, R = Space::rot;
  std::uint8_t& fl = h.flags[l];
  T* f = h.force + static_cast<std::ptrdiff_t>(l) * D;
  T* m = h.moment + static_cast<std::ptrdiff_t>(l) * 2 * R;
  if (fl & link_ruptured) { // broken: its force was zeroed when it broke
    for (int r = 0; r < 2 * R; ++r)
      m[r] = 0;
    return;
  }
  const auto& ki = kin[h.bi[l]];
  const auto& kj = kin[h.bj[l]];
  const T* pi = h.pi + static_cast<std::ptrdiff_t>(l) * D;
  const T* pj = h.pj + static_cast<std::ptrdiff_t>(l) * D;
  const T* a = h.axis + static_cast<std::ptrdiff_t>(l) * D;
  T ri[D], rj[D], du[D];
  for (int d = 0; d < D; ++d) {
    ri[d] = pi[d] - ki.c[d];
    rj[d] = pj[d] - kj.c[d];
  }
  // Relative velocity of bj's point against bi's: v + w x r on each block.
  if constexpr (D == 2) {
    du[0] = ((kj.v[0] - kj.w[0] * rj[1]) - (ki.v[0] - ki.w[0] * ri[1])) * dt;
    du[1] = ((kj.v[1] + kj.w[0] * rj[0]) - (ki.v[1] + ki.w[0] * ri[0])) * dt;
  } else {
    du[0] = ((kj.v[0] + kj.w[1] * rj[2] - kj.w[2] * rj[1]) -
             (ki.v[0] + ki.w[1] * ri[2] - ki.w[2] * ri[1])) *
            dt;
    du[1] = ((kj.v[1] + kj.w[2] * rj[0] - kj.w[0] * rj[2]) -
             (ki.v[1] + ki.w[2] * ri[0] - ki.w[0] * ri[2])) *
            dt;
    du[2] = ((kj.v[2] + kj.w[0] * rj[1] - kj.w[1] * rj[0]) -
             (ki.v[2] + ki.w[0] * ri[1] - ki.w[1] * ri[0])) *
            dt;
  }
  // The springs pull bi toward bj's motion: axial ka along a, shear ks across it.
  T dn = 0;
  for (int d = 0; d < D; ++d)
    dn += du[d] * a[d];
  const T ka = h.ka[l], ks = h.ks[l];
  for (int d = 0; d < D; ++d)
    f[d] += ka * dn * a[d] + ks * (du[d] - dn * a[d]);
  // Axial force N (tension > 0) and shear S, each capped at its capacity.
  T n = 0;
  for (int d = 0; d < D; ++d)
    n += f[d] * a[d];
  T s[D], s2 = 0;
  for (int d = 0; d < D; ++d) {
    s[d] = f[d] - n * a[d];
    s2 += s[d] * s[d];
  }
  std::uint8_t state = static_cast<std::uint8_t>(fl & link_ruptures);
  const bool tendon = h.kind[l] == static_cast<std::uint8_t>(link_kind::tendon);
  if (tendon && n < T(0)) {
    n = 0; // a cable does not push
    state |= link_slack;
  }
  const T ca = h.cap_a[l], cs = h.cap_s[l];
  bool over = false;
  if (n > ca || n < -ca) {
    over = true;
    n = n > 0 ? ca : -ca;
  }
  T scale = 1;
  if (s2 > cs * cs) {
    over = true;
    scale = cs / std::sqrt(s2);
  }
  if (over) {
    if (fl & link_ruptures) {
      fl = static_cast<std::uint8_t>(link_ruptures | link_ruptured);
      for (int d = 0; d < D; ++d)
        f[d] = 0;
      for (int r = 0; r < 2 * R; ++r)
        m[r] = 0;
      return;
    }
    state |= link_yielding;
  }
  for (int d = 0; d < D; ++d)
    f[d] = n * a[d] + scale * s[d];
  fl = state;
  // Moments r x f on bi and r x (-f) on bj.
  if constexpr (D == 2) {
    m[0] = ri[0] * f[1] - ri[1] * f[0];
    m[1] = -(rj[0] * f[1] - rj[1] * f[0]);
  } else {
    m[0] = ri[1] * f[2] - ri[2] * f[1];
    m[1] = ri[2] * f[0] - ri[0] * f[2];
    m[2] = ri[0] * f[1] - ri[1] * f[0];
    m[3] = -(rj[1] * f[2] - rj[2] * f[1]);
    m[4] = -(rj[2] * f[0] - rj[0] * f[2]);
    m[5] = -(rj[0] * f[1] - rj[1] * f[0]);
  }
}

/// Live links [begin, end) of the list (the stepper's phase A; each writes only its own slot).
template <class Space, class Kin, class T>
inline void link_forces(const links_hot<T>& h, const Kin* kin, int begin, int end, T dt) {
  for (int q = begin; q < end; ++q)
    link_force<Space>(h, kin, h.live[q], dt);
}

/// Adds blocks [b0, b1)'s links to their sums (D + R per block), each block in ascending order.
template <class Space, class T>
inline void add_link_sums(const links_hot<T>& h, T* acc, int b0, int b1) {
  constexpr int D = Space::dim, R = Space::rot, W = D + R;
  for (int b = b0; b < b1; ++b) {
    T* s = acc + static_cast<std::ptrdiff_t>(b) * W;
    for (int q = h.offset[b]; q < h.offset[b + 1]; ++q) {
      const int l = h.entry[q] >> 1, side = h.entry[q] & 1;
      const T* f = h.force + static_cast<std::ptrdiff_t>(l) * D;
      const T* m = h.moment + static_cast<std::ptrdiff_t>(l) * 2 * R + side * R;
      for (int d = 0; d < D; ++d)
        s[d] += side ? -f[d] : f[d];
      for (int r = 0; r < R; ++r)
        s[D + r] += m[r];
    }
  }
}

} // namespace fdem::detail
