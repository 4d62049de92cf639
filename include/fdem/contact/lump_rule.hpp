// Lump-point rules (docs/MODEL.md sect. 3): where a patch's 4 points (2 in plane strain) sit and
// what share of the area each carries. The corner rule keeps the rigid-limit moment capacity
// (toppling at tan b = b/h); the Gauss rule keeps the elastic rotational stiffness exactly.
#pragma once

#include "fdem/contact/patch.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/geometry/polygon.hpp"

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <vector>

namespace fdem {

/// Lump points of one patch in the patch frame: in-plane offsets from the centroid (a along the
/// tangent, b along normal x tangent; b = 0 in plane strain) and area shares summing to A.
template <class Space> struct lump_points { std::array<double, Space::points> a{}, b{}, area{}; };

namespace detail {

/// A rule needs a patch with positive finite area: a segment (2 ends) in plane strain, a polygon
/// of at least 3 vertices in 3D. Anything else is refused before a point is placed.
inline void check_patch(const contact_patch<plane_strain>& p) {
  require(p.outline.size() == 2, "contact patch outline size", p.outline.size(),
          "a plane-strain patch is a segment with 2 ends");
  require_positive("contact patch area [m^2/m]", p.area);
}
inline void check_patch(const contact_patch<space_3d>& p) {
  require(p.outline.size() >= 3, "contact patch outline size", p.outline.size(),
          "a 3D patch is a polygon with at least 3 vertices");
  require_positive("contact patch area [m^2]", p.area);
}

/// Non-negative weights w (sum A, first moments A c = 0 about the centroid) at the given points,
/// closest to equal shares: the minimum-norm correction, with points whose weight would go
/// negative dropped (active set), so centroid and area stay exact.
inline std::array<double, 4> centroid_weights(const std::array<geometry::vec2, 4>& p, double area) {
  std::array<bool, 4> on{true, true, true, true};
  std::array<double, 4> w{};
  for (int iter = 0; iter < 4; ++iter) {
    Eigen::Matrix<double, 3, 4> v = Eigen::Matrix<double, 3, 4>::Zero();
    Eigen::Vector4d w0 = Eigen::Vector4d::Zero();
    int count = 0;
    for (int k = 0; k < 4; ++k)
      if (on[static_cast<std::size_t>(k)]) ++count;
    for (int k = 0; k < 4; ++k)
      if (on[static_cast<std::size_t>(k)]) {
        v(0, k) = 1.0;
        v(1, k) = p[static_cast<std::size_t>(k)].x();
        v(2, k) = p[static_cast<std::size_t>(k)].y();
        w0(k) = area / count;
      }
    const Eigen::Vector3d rhs(area, 0.0, 0.0);
    const Eigen::Matrix3d g = v * v.transpose();
    const Eigen::Vector4d sol = w0 + v.transpose() * g.ldlt().solve(rhs - v * w0);
    bool ok = true;
    for (int k = 0; k < 4; ++k) {
      w[static_cast<std::size_t>(k)] = on[static_cast<std::size_t>(k)] ? sol(k) : 0.0;
      if (w[static_cast<std::size_t>(k)] < -1e-12 * area) {
        on[static_cast<std::size_t>(k)] = false;
        ok = false;
      }
    }
    if (ok) break;
  }
  for (double& x : w)
    x = std::max(x, 0.0);
  return w;
}

/// The 4 vertices of `poly` spanning the largest quadrilateral (a triangle gets the midpoint of
/// its longest edge as a 4th point).
inline std::array<geometry::vec2, 4> extreme_quad(const geometry::polygon& poly) {
  const std::size_t n = poly.size();
  if (n == 4) return {poly[0], poly[1], poly[2], poly[3]};
  if (n == 3) {
    std::size_t longest = 0;
    double len = -1;
    for (std::size_t i = 0; i < 3; ++i) {
      const double l = (poly[(i + 1) % 3] - poly[i]).norm();
      if (l > len) {
        len = l;
        longest = i;
      }
    }
    return {poly[0], poly[1], poly[2], 0.5 * (poly[longest] + poly[(longest + 1) % 3])};
  }
  std::array<std::size_t, 4> best{0, 1, 2, 3};
  double best_area = -1;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t k = j + 1; k < n; ++k)
        for (std::size_t l = k + 1; l < n; ++l) {
          const double ar = geometry::signed_area({poly[i], poly[j], poly[k], poly[l]});
          if (ar > best_area) {
            best_area = ar;
            best = {i, j, k, l};
          }
        }
  return {poly[best[0]], poly[best[1]], poly[best[2]], poly[best[3]]};
}

} // namespace detail

/// Corner rule (default): points at the patch's corners. A parallelogram gets its 4 vertices with
/// A/4 each; other patches get the 4 extreme vertices with weights that keep area and centroid
/// exact. A segment (plane strain) gets its two ends with A/2 each.
struct corner_rule {
  static constexpr const char* name = "corner";
  lump_points<plane_strain> operator()(const contact_patch<plane_strain>& p) const {
    detail::check_patch(p);
    lump_points<plane_strain> lp;
    lp.a = {p.outline[0].x(), p.outline[1].x()};
    lp.area = {0.5 * p.area, 0.5 * p.area};
    return lp;
  }
  lump_points<space_3d> operator()(const contact_patch<space_3d>& p) const {
    detail::check_patch(p);
    const auto q = detail::extreme_quad(p.outline);
    const auto w = detail::centroid_weights(q, p.area);
    lump_points<space_3d> lp;
    for (std::size_t k = 0; k < 4; ++k) {
      lp.a[k] = q[k].x();
      lp.b[k] = q[k].y();
      lp.area[k] = w[k];
    }
    return lp;
  }
};

/// Gauss rule: points that reproduce area, centroid and second moments exactly, at
/// c +/- sqrt(I1/A) e1 +/- sqrt(I2/A) e2 (the patch frame is its principal frame), A/4 each;
/// on a segment, c +/- L/(2 sqrt 3) with A/2 each.
struct gauss_rule {
  static constexpr const char* name = "gauss";
  lump_points<plane_strain> operator()(const contact_patch<plane_strain>& p) const {
    detail::check_patch(p);
    const double half = 0.5 * (p.outline[1].x() - p.outline[0].x()) / std::sqrt(3.0);
    lump_points<plane_strain> lp;
    lp.a = {-half, half};
    lp.area = {0.5 * p.area, 0.5 * p.area};
    return lp;
  }
  lump_points<space_3d> operator()(const contact_patch<space_3d>& p) const {
    detail::check_patch(p);
    const auto m = geometry::moments(p.outline);
    // The patch frame is principal, so i_xy ~ 0: sqrt(I/A) is the radius of gyration per axis.
    const double ra = std::sqrt(std::max(m.i_yy, 0.0) / m.area);
    const double rb = std::sqrt(std::max(m.i_xx, 0.0) / m.area);
    lump_points<space_3d> lp;
    const double sa[4] = {-1, 1, 1, -1}, sb[4] = {-1, -1, 1, 1};
    for (std::size_t k = 0; k < 4; ++k) {
      lp.a[k] = m.centroid.x() + sa[k] * ra;
      lp.b[k] = m.centroid.y() + sb[k] * rb;
      lp.area[k] = 0.25 * p.area;
    }
    return lp;
  }
};

/// All points at the centroid: one effective contact point per patch, no moment capacity from
/// the patch itself (the accuracy study's yardstick of what lump points buy).
struct centre_rule {
  static constexpr const char* name = "centre";
  template <class Space> lump_points<Space> operator()(const contact_patch<Space>& p) const {
    detail::check_patch(p);
    lump_points<Space> lp;
    for (auto& s : lp.area)
      s = p.area / Space::points;
    return lp;
  }
};

} // namespace fdem
