// Where a straight element runs through the blocks: the chord of the line in each convex block
// (Cyrus-Beck clipping on the block's edges or faces), in order along the element, and the joints
// it crosses where one block's chord ends and the next one's begins.
#pragma once

#include "fdem/blocks/block_shape.hpp"
#include "fdem/blocks/space.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace fdem {

/// The part [t_in, t_out] of a line x(t) = origin + t dir (|dir| = 1) inside one block.
struct chord {
  int block;
  double t_in, t_out;
};

namespace detail {

/// Narrows [lo, hi] to the half-space n . (x - q) <= 0 along the line (Cyrus-Beck).
inline void clip_to_half_space(double n_dot_dir, double n_dot_offset, double& lo, double& hi) {
  // n . (origin + t dir) - n . q <= 0  <=>  t n_dot_dir <= -n_dot_offset
  if (n_dot_dir == 0) {
    if (n_dot_offset > 0) hi = lo - 1; // parallel and outside: empty
    return;
  }
  const double t = -n_dot_offset / n_dot_dir;
  if (n_dot_dir > 0)
    hi = std::min(hi, t);
  else
    lo = std::max(lo, t);
}

inline bool line_chord(const block_shape<plane_strain>& s, const Eigen::Vector2d& origin,
                       const Eigen::Vector2d& dir, double& lo, double& hi) {
  const auto& p = s.outline;
  lo = -HUGE_VAL;
  hi = HUGE_VAL;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d e = p[(i + 1) % p.size()] - p[i];
    const Eigen::Vector2d n(e.y(), -e.x()); // outward for a counter-clockwise outline
    clip_to_half_space(n.dot(dir), n.dot(origin - p[i]), lo, hi);
  }
  return hi > lo;
}

inline bool line_chord(const block_shape<space_3d>& s, const Eigen::Vector3d& origin,
                       const Eigen::Vector3d& dir, double& lo, double& hi) {
  lo = -HUGE_VAL;
  hi = HUGE_VAL;
  for (const auto& f : s.body.faces)
    clip_to_half_space(f.normal.dot(dir), f.normal.dot(origin) - f.offset, lo, hi);
  return hi > lo;
}

} // namespace detail

/// The chords of the line origin + t dir (dir a unit vector) through the blocks with
/// `active[b]` nonzero, longer than `tol`, ordered along the line (by t_in, then block index).
template <class Space, class Vec>
std::vector<chord> chords_along(const std::vector<block_shape<Space>>& shapes,
                                const std::vector<std::uint8_t>& active, const Vec& origin,
                                const Vec& dir, double tol) {
  std::vector<chord> out;
  for (std::size_t b = 0; b < shapes.size(); ++b) {
    if (!active[b]) continue;
    double lo, hi;
    if (detail::line_chord(shapes[b], origin, dir, lo, hi) && hi - lo > tol)
      out.push_back({static_cast<int>(b), lo, hi});
  }
  std::sort(out.begin(), out.end(), [](const chord& a, const chord& b) {
    return a.t_in != b.t_in ? a.t_in < b.t_in : a.block < b.block;
  });
  return out;
}

} // namespace fdem
