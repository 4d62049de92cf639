// Hydrostatic pressure p = gamma_w max(0, z_w(x, y) - z) integrated over a face: a segment in the
// section or a planar polygon in 3D, as one resultant (the force magnitude and the point it acts
// through). Exact for a level and for the section's polyline (the integrals are split where the
// surface bends and where it crosses the face); a gridded or general surface is subdivided.
#pragma once

#include "fdem/effects/water_table.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

namespace fdem {

/// The resultant of a pressure on a face: magnitude = integral of p over the face [N, or N/m in
/// plane strain], acting normal to the face through `point` (meaningless when magnitude is 0).
template <int D> struct pressure_resultant {
  double magnitude = 0.0;
  Eigen::Matrix<double, D, 1> point = Eigen::Matrix<double, D, 1>::Zero();
};

namespace detail {

/// Adds the resultant of a linear pressure piece (magnitude f at point x) to an accumulated one.
template <int D>
void add_piece(pressure_resultant<D>& r, double f, const Eigen::Matrix<double, D, 1>& x,
               Eigen::Matrix<double, D, 1>& moment) {
  r.magnitude += f;
  moment += f * x;
}

/// The part of polygon `v` (values h at its vertices, linear between) where h >= 0.
template <class V>
void clip_non_negative(const std::vector<V>& v, const std::vector<double>& h, std::vector<V>& out,
                       std::vector<double>& out_h) {
  out.clear();
  out_h.clear();
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    if (h[i] >= 0) {
      out.push_back(v[i]);
      out_h.push_back(h[i]);
    }
    if ((h[i] >= 0) != (h[j] >= 0)) {
      const double t = h[i] / (h[i] - h[j]);
      out.push_back(v[i] + t * (v[j] - v[i]));
      out_h.push_back(0.0);
    }
  }
}

/// Pieces per y-interval for a surface that is not piecewise linear along a face.
constexpr int curved_surface_pieces = 16;

} // namespace detail

/// The resultant of p = gamma_w max(0, z_w - z) on the segment from a to b ((y, z) points).
inline pressure_resultant<2> segment_pressure(const water_table& w, double gamma_w,
                                              const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  pressure_resultant<2> r;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  const double len = (b - a).norm();
  if (!(len > 0)) return r;
  // Parameters t in [0, 1] where the surface bends (its vertices' y on the segment).
  std::vector<double> ts{0.0, 1.0};
  const double dy = b.x() - a.x();
  if (dy != 0)
    for (double y : w.breaks_y()) {
      const double t = (y - a.x()) / dy;
      if (t > 0 && t < 1) ts.push_back(t);
    }
  std::sort(ts.begin(), ts.end());
  const bool curved = w.type() == water_table::kind::grid || w.type() == water_table::kind::surface;
  auto head = [&](double t) {
    const Eigen::Vector2d p = a + t * (b - a);
    return w.at(0.0, p.x()) - p.y();
  };
  for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
    const int pieces = curved ? detail::curved_surface_pieces : 1;
    for (int q = 0; q < pieces; ++q) {
      double t0 = ts[k] + (ts[k + 1] - ts[k]) * q / pieces;
      double t1 = ts[k] + (ts[k + 1] - ts[k]) * (q + 1) / pieces;
      double h0 = head(t0), h1 = head(t1);
      if (h0 <= 0 && h1 <= 0) continue;
      if (h0 < 0 || h1 < 0) { // the surface crosses the piece: keep the wet part
        const double tc = t0 + (t1 - t0) * h0 / (h0 - h1);
        if (h0 < 0) {
          t0 = tc;
          h0 = 0;
        } else {
          t1 = tc;
          h1 = 0;
        }
      }
      const double l = (t1 - t0) * len;
      const double f = gamma_w * l * 0.5 * (h0 + h1);
      if (!(f > 0)) continue;
      // The trapezoid's centroid along the piece.
      const double s = (h0 + 2 * h1) / (3 * (h0 + h1));
      detail::add_piece<2>(r, f, a + (t0 + s * (t1 - t0)) * (b - a), moment);
    }
  }
  if (r.magnitude > 0) r.point = moment / r.magnitude;
  return r;
}

/// The resultant of p = gamma_w max(0, z_w - z) on the planar polygon `loop` (3D points).
inline pressure_resultant<3> polygon_pressure(const water_table& w, double gamma_w,
                                              const std::vector<Eigen::Vector3d>& loop) {
  using V = Eigen::Vector3d;
  pressure_resultant<3> r;
  V moment = V::Zero();
  if (loop.size() < 3) return r;
  // Slabs between the surface's bends in y (where it is planar), then, for a curved surface,
  // triangles subdivided 4^depth times.
  std::vector<double> ys = w.breaks_y();
  const bool curved = w.type() == water_table::kind::grid || w.type() == water_table::kind::surface;
  const int depth = curved ? 3 : 0;
  std::vector<V> tmp;
  std::vector<double> tmp_h;
  auto integrate_triangle = [&](const V& p0, const V& p1, const V& p2) {
    const std::vector<V> tri{p0, p1, p2};
    std::vector<double> hv(3);
    for (int k = 0; k < 3; ++k)
      hv[static_cast<std::size_t>(k)] =
          w.at(tri[static_cast<std::size_t>(k)].x(), tri[static_cast<std::size_t>(k)].y()) -
          tri[static_cast<std::size_t>(k)].z();
    std::vector<V> wet;
    std::vector<double> wh;
    detail::clip_non_negative(tri, hv, wet, wh);
    for (std::size_t k = 1; k + 1 < wet.size(); ++k) {
      const V &a = wet[0], &b = wet[k], &c = wet[k + 1];
      const double area = 0.5 * (b - a).cross(c - a).norm();
      const double hs = wh[0] + wh[k] + wh[k + 1];
      const double f = gamma_w * area * hs / 3.0;
      if (!(f > 0)) continue;
      // Centroid of the linear pressure on the triangle: (sum h_i x_i + sum h sum x) / (4 sum h).
      const V x = (wh[0] * a + wh[k] * b + wh[k + 1] * c + hs * (a + b + c)) / (4.0 * hs);
      detail::add_piece<3>(r, f, x, moment);
    }
  };
  auto subdivide = [&](auto&& self, const V& a, const V& b, const V& c, int level) -> void {
    if (level == 0) return integrate_triangle(a, b, c);
    const V ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
    self(self, a, ab, ca, level - 1);
    self(self, ab, b, bc, level - 1);
    self(self, ca, bc, c, level - 1);
    self(self, ab, bc, ca, level - 1);
  };
  auto integrate_polygon = [&](const std::vector<V>& poly) {
    for (std::size_t k = 1; k + 1 < poly.size(); ++k)
      subdivide(subdivide, poly[0], poly[k], poly[k + 1], depth);
  };
  if (ys.empty()) {
    integrate_polygon(loop);
  } else {
    // Slab [y_{k-1}, y_k] for k = 0..n (unbounded at both ends).
    for (std::size_t k = 0; k <= ys.size(); ++k) {
      std::vector<V> piece = loop;
      std::vector<double> ph;
      if (k > 0) { // y >= ys[k-1]
        ph.clear();
        for (const V& p : piece)
          ph.push_back(p.y() - ys[k - 1]);
        detail::clip_non_negative(piece, ph, tmp, tmp_h);
        piece = tmp;
      }
      if (k < ys.size() && piece.size() >= 3) { // y <= ys[k]
        ph.clear();
        for (const V& p : piece)
          ph.push_back(ys[k] - p.y());
        detail::clip_non_negative(piece, ph, tmp, tmp_h);
        piece = tmp;
      }
      if (piece.size() >= 3) integrate_polygon(piece);
    }
  }
  if (r.magnitude > 0) r.point = moment / r.magnitude;
  return r;
}

} // namespace fdem
