// The paper's slope cross-section (Figs. 2 and 10): base, natural slope at alpha, plateau; the
// geometry the slope presets and their excavation procedures are written in.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/geometry/polygon.hpp"
#include "fdem/lem/plane_failure.hpp"
#include "fdem/rockmass/material.hpp"

#include <cmath>

namespace fdem {

/// The cross-section of Fig. 2 / Fig. 10: a base of thickness `base` under the toe at
/// (y, z) = (0, base); the natural slope rises at `alpha` over a horizontal run `slope_run` to
/// the crest; a plateau runs to the back boundary at y = `width`.
struct slope_geometry {
  double alpha = deg(45);  ///< natural slope angle [rad]
  double width = 70.0;     ///< Y_L [m]
  double slope_run = 50.0; ///< horizontal extent of the natural slope [m] (plateau d = width - run)
  double base = 10.0;      ///< z_toe, thickness below the toe level [m]
  double length_x = 50.0;  ///< X_L [m], used by the 3D model

  double height() const { return slope_run * std::tan(alpha); } ///< crest above the toe [m]
  double plateau() const { return width - slope_run; }          ///< d [m]
  double top() const { return base + height(); }                ///< Z_L of Fig. 2 [m]

  void validate() const {
    detail::require(std::isfinite(alpha) && alpha > 0 && alpha < deg(90), "slope alpha [rad]",
                    alpha, "must be in (0, pi/2)");
    detail::require_positive("slope width Y_L [m]", width);
    detail::require_positive("slope run [m]", slope_run);
    detail::require(slope_run <= width, "slope run [m]", slope_run,
                    "must not exceed the width Y_L");
    detail::require_non_negative("slope base z_toe [m]", base);
    detail::require_positive("slope length_x X_L [m]", length_x);
  }
  /// Counter-clockwise section: (0,0) (Y_L,0) (Y_L,Z_L) (run,Z_L) (0,base) [(0,0) if base = 0].
  geometry::polygon section() const {
    geometry::polygon p{{0.0, 0.0}, {width, 0.0}, {width, top()}};
    if (slope_run < width) p.emplace_back(slope_run, top());
    if (base > 0) p.emplace_back(0.0, base);
    return p;
  }
  /// The paper's Fig. 2 slope at angle alpha: Y_L 70 m, run 50 m (d = 20 m), base 10 m, X_L 50 m.
  static slope_geometry paper_fig2(double alpha) { return {alpha, 70.0, 50.0, 10.0, 50.0}; }
  /// A slope at `alpha` tall enough that the plane at `theta` through the foot of a cut `depth`
  /// deep exits on the natural face (Sect. 4.5's case 1, a triangular wedge, as Eq. 9 assumes):
  /// the exit lies D tan theta / (tan theta - tan alpha) above the toe; the slope height is that
  /// times `margin`, rounded up to a multiple of `round`, with a plateau `plateau` wide behind
  /// the crest (the plane reaches the crest level before the back boundary).
  static slope_geometry holding_triangle(double alpha, double theta, double depth,
                                         double margin = 1.15, double plateau = 10.0,
                                         double base = 10.0, double length_x = 50.0,
                                         double round = 10.0) {
    detail::require(std::isfinite(alpha) && alpha > 0 && alpha < deg(90), "slope alpha [rad]",
                    alpha, "must be in (0, pi/2)");
    detail::require(std::isfinite(theta) && theta > alpha && theta < deg(90), "slope theta [rad]",
                    theta, "must be in (alpha, pi/2): a flatter plane cuts off no triangle");
    detail::require_positive("wedge depth [m]", depth);
    detail::require(std::isfinite(margin) && margin >= 1, "wedge height margin", margin,
                    "must be >= 1");
    detail::require_non_negative("plateau width [m]", plateau);
    detail::require_positive("height rounding [m]", round);
    const double ta = std::tan(alpha), tt = std::tan(theta);
    const double height = round * std::ceil(margin * depth * tt / (tt - ta) / round - 1e-9);
    const double run = height / ta;
    const slope_geometry g{alpha, run + plateau, run, base, length_x};
    g.validate();
    return g;
  }
  /// The LEM's view of the part above the toe level (Fig. 10, z_toe = 0).
  lem::plateau_slope lem_slope() const { return {alpha, height(), width, plateau()}; }
};

} // namespace fdem
