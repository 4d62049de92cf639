// Water on a block of a y-z section: a phreatic surface z_w(y) with hydrostatic pressure
// gamma_w max(0, z_w - z) on every face of the block (base, crack, submerged ground), or Hoek &
// Bray's distribution along one sliding plane; the force is the exact integral of the pressure.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/lem/loads.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace fdem::lem {

/// A phreatic surface in the section: vertices (y, z_w) with y strictly increasing, linear between
/// them; it must span the block it loads (a surface that stops short of it is refused).
struct phreatic_surface {
  std::vector<Eigen::Vector2d> points;
};

/// Which water a section's block carries: none; `phreatic` (hydrostatic under a phreatic surface,
/// on every face of the block below it: the base, a tension crack, a submerged face or toe), or
/// `hoek_bray` (the textbook's plane failure water of lem/hoek_bray_plane.hpp on the block's base
/// and crack, `fill` the crack's filled fraction).
enum class section_water_kind { dry, phreatic, hoek_bray };

/// Water on a section's block.
struct section_water {
  section_water_kind kind = section_water_kind::dry;
  phreatic_surface surface;    ///< for `phreatic`
  double fill = 0.0;           ///< for `hoek_bray`, in [0, 1]
  double unit_weight = 9.81e3; ///< gamma_w (N/m^3)
};

/// Hoek & Bray's plane-failure water as heads (m of water), one description for the DEM and the
/// LEM alike. The sliding surface runs from its daylight point `foot` up to `top` (the crack's
/// base, or the plane's exit without a crack). With a crack holding z_w of water, the head on the
/// plane falls linearly from z_w at `top` to zero at `foot` and the crack is hydrostatic up to
/// that level; without a crack the head is zero at both ends and `peak_head` at mid-length.
struct textbook_plane_water {
  Eigen::Vector2d foot = Eigen::Vector2d::Zero();
  Eigen::Vector2d top = Eigen::Vector2d::Zero();
  bool has_crack = false;
  double crack_water_depth = 0.0; ///< z_w (m), with a crack
  double peak_head = 0.0;         ///< the mid-length head (m), without one

  /// Head at the point of the sliding surface nearest `x`; 0 beyond its ends.
  double plane_head(const Eigen::Vector2d& x) const {
    const Eigen::Vector2d span = top - foot;
    double u = (x - foot).dot(span) / span.squaredNorm();
    if (!(u >= -1e-9 && u <= 1.0 + 1e-9)) return 0.0; // round-off at the ends stays on the plane
    u = std::clamp(u, 0.0, 1.0);
    return has_crack ? crack_water_depth * u : peak_head * (1.0 - std::abs(2.0 * u - 1.0));
  }
  /// Head in the crack at height x.z: the water level less x.z, negative above the water.
  double crack_head(const Eigen::Vector2d& x) const {
    return has_crack ? top.y() + crack_water_depth - x.y() : 0.0;
  }
};

/// The textbook's water at `fill` (in [0, 1]) on a sliding surface from `foot` up to `top`, under
/// a crack of height `crack_height` (m) above `top` (z_w = fill times it), or without a crack
/// when crack_height is 0 (peak head fill times half the rise from foot to top).
inline textbook_plane_water make_textbook_plane_water(const Eigen::Vector2d& foot,
                                                      const Eigen::Vector2d& top, double fill,
                                                      double crack_height) {
  fdem::detail::require(foot.allFinite() && top.allFinite() && top.y() > foot.y(), "top",
                        top.transpose(),
                        "must be finite and above foot: the sliding surface rises into the slope");
  fdem::detail::require_non_negative("crack_height", crack_height);
  detail::require_water(fill, 1.0);
  textbook_plane_water w;
  w.foot = foot;
  w.top = top;
  w.has_crack = crack_height > 0.0;
  w.crack_water_depth = fill * crack_height;
  w.peak_head = w.has_crack ? 0.0 : 0.5 * fill * (top.y() - foot.y());
  return w;
}

namespace detail {

inline void require_phreatic(const phreatic_surface& s) {
  fdem::detail::require(s.points.size() >= 2, "water.surface size", s.points.size(),
                        "needs at least 2 vertices (y, z_w)");
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    fdem::detail::require(s.points[i].allFinite(), "water.surface vertex", s.points[i].transpose(),
                          "must be finite");
    if (i > 0)
      fdem::detail::require(s.points[i].x() > s.points[i - 1].x(), "water.surface vertex y",
                            s.points[i].x(),
                            "must exceed the previous vertex's y: the surface must be a single-"
                            "valued z_w(y) with y strictly increasing");
  }
}

inline void require_section_water(const section_water& w) {
  require_water(w.kind == section_water_kind::hoek_bray ? w.fill : 0.0, w.unit_weight);
  if (w.kind == section_water_kind::phreatic) require_phreatic(w.surface);
}

/// z_w at y, linear between the vertices; y must lie within the surface's span.
inline double phreatic_level(const phreatic_surface& s, double y) {
  const auto& p = s.points;
  const double slack = 1e-12 * std::max({1.0, std::abs(p.front().x()), std::abs(p.back().x())});
  if (y < p.front().x() - slack || y > p.back().x() + slack) {
    std::ostringstream os;
    os << "must be within the water surface's span [" << p.front().x() << ", " << p.back().x()
       << "] m: the surface stops short of the block it loads";
    const std::string allowed = os.str();
    fdem::detail::require(false, "block y", y, allowed.c_str());
  }
  const auto it = std::upper_bound(p.begin(), p.end(), y,
                                   [](double v, const Eigen::Vector2d& q) { return v < q.x(); });
  if (it == p.begin()) return p.front().y();
  if (it == p.end()) return p.back().y();
  const Eigen::Vector2d& a = *(it - 1);
  const Eigen::Vector2d& b = *it;
  return a.y() + (b.y() - a.y()) * (y - a.x()) / (b.x() - a.x());
}

/// Integral of max(0, h) along the segment a-b (m * m of head), for a head h that is linear
/// between the segment parameters `breaks` (sorted, in [0, 1], including 0 and 1): exact.
template <class Head>
double positive_head_integral(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                              const std::vector<double>& breaks, const Head& head) {
  const double length = (b - a).norm();
  double total = 0.0;
  for (std::size_t k = 1; k < breaks.size(); ++k) {
    const double t0 = breaks[k - 1], t1 = breaks[k];
    if (t1 <= t0) continue;
    const double h0 = head(a + t0 * (b - a)), h1 = head(a + t1 * (b - a));
    const double piece = (t1 - t0) * length;
    if (h0 >= 0.0 && h1 >= 0.0)
      total += 0.5 * (h0 + h1) * piece;
    else if (h0 > 0.0 || h1 > 0.0) {
      const double hp = std::max(h0, h1);
      total += 0.5 * hp * piece * hp / (hp - std::min(h0, h1));
    }
  }
  return total;
}

/// The segment parameters where a-b crosses the phreatic surface's vertices, with 0 and 1.
inline std::vector<double> phreatic_breaks(const phreatic_surface& s, const Eigen::Vector2d& a,
                                           const Eigen::Vector2d& b) {
  std::vector<double> t{0.0, 1.0};
  const double dy = b.x() - a.x();
  if (dy != 0.0)
    for (const Eigen::Vector2d& q : s.points) {
      const double u = (q.x() - a.x()) / dy;
      if (u > 0.0 && u < 1.0) t.push_back(u);
    }
  std::sort(t.begin(), t.end());
  return t;
}

/// Water force (N/m) on the block across its edge a-b, the block on the edge's left (a
/// counter-clockwise polygon's edge): gamma_w times the head's integral, along the inward normal.
inline Eigen::Vector2d edge_water_force(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                        double gamma_w, double head_integral) {
  const Eigen::Vector2d t = b - a;
  const double length = t.norm();
  if (length == 0.0) return Eigen::Vector2d::Zero();
  const Eigen::Vector2d inward(-t.y() / length, t.x() / length);
  return gamma_w * head_integral * inward;
}

} // namespace detail
} // namespace fdem::lem
