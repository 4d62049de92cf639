// Excavation procedures (docs/MODEL.md sect. 6, Fig. 5): a procedure maps an excavation depth to
// the region removed from the cross-section; a plan is the list of stages a procedure takes.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/scene/slope.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace fdem {

/// The excavated region of a stage: the rock in front of the face (y < y_face) above the floor
/// (z > z_floor). A block is removed when its centroid lies in the region.
struct cut {
  double y_face = 0.0;
  double z_floor = 0.0;
  bool contains(const Eigen::Vector2d& yz) const { return yz.x() < y_face && yz.y() > z_floor; }
  /// The toe of the cut, (y, z) = (y_face, z_floor): the foot of its face, where the plane of
  /// Eq. 8's wedge passes (a vertical column at depth D: (D / tan(alpha), z_toe)).
  Eigen::Vector2d toe() const { return {y_face, z_floor}; }
};

/// The most stages a plan or a critical-depth search may have: a step so small that it would
/// take more is refused, naming it (1e5 stages of even a tiny model would run for days, and a
/// count beyond INT_MAX would overflow the stage counter).
constexpr double max_excavation_stages = 1e5;

/// One stage of a plan: the depth it reaches (height of the cut face) and its region.
struct excavation_stage {
  double depth = 0.0;
  fdem::cut region{};
};
using excavation_plan = std::vector<excavation_stage>;

/// How a slope is excavated: vertical columns (Fig. 5a: the floor stays at the toe level and the
/// face advances, the cut face height is the depth), or horizontal layers (Fig. 5b: the face
/// stands at its final position, for `final_depth`, and the floor is lowered from the top).
struct excavation_procedure {
  enum kind_type { vertical_column, horizontal_layer };
  kind_type kind = vertical_column;
  double final_depth = 0.0; ///< horizontal layers only: the depth whose face position is used [m]

  static excavation_procedure vertical() { return {vertical_column, 0.0}; }
  static excavation_procedure horizontal(double final_depth) {
    return {horizontal_layer, final_depth};
  }
  const char* name() const {
    return kind == vertical_column ? "vertical_column" : "horizontal_layer";
  }

  /// The deepest depth this procedure can reach on `g` [m].
  double max_depth(const slope_geometry& g) const {
    return kind == vertical_column ? g.height() : final_depth;
  }
  /// The region removed once the excavation has reached `depth`. Throws for a stage outside the
  /// domain (a depth below zero or beyond the slope height).
  fdem::cut at(const slope_geometry& g, double depth) const {
    g.validate();
    detail::require(std::isfinite(depth) && depth >= 0, "excavation depth [m]", depth,
                    "must be finite and >= 0");
    const double h = g.height();
    if (kind == vertical_column) {
      detail::require(
          depth <= h * (1 + 1e-12), "excavation depth [m]", depth,
          ("is outside the domain: the slope is " + std::to_string(h) + " m high").c_str());
      return {depth / std::tan(g.alpha), g.base};
    }
    detail::require(final_depth > 0 && final_depth <= h * (1 + 1e-12),
                    "horizontal-layer final depth [m]", final_depth,
                    ("is outside the domain: must be in (0, " + std::to_string(h) + "]").c_str());
    detail::require(depth <= final_depth * (1 + 1e-12), "excavation depth [m]", depth,
                    "exceeds the horizontal-layer procedure's final depth");
    return {final_depth / std::tan(g.alpha), g.base + final_depth - depth};
  }

  /// Stages every `step` metres of depth up to `max_depth` (0 = as deep as the procedure goes).
  excavation_plan plan(const slope_geometry& g, double step, double max = 0.0) const {
    detail::require_positive("excavation step [m]", step);
    detail::require_non_negative("excavation max depth [m]", max);
    const double top = max > 0 ? max : max_depth(g);
    detail::require(top / step <= max_excavation_stages, "excavation step [m]", step,
                    "gives more than 1e5 stages (max_excavation_stages): use a larger step");
    excavation_plan p;
    const int n = static_cast<int>(std::floor(top / step + 1e-9));
    for (int k = 1; k <= n; ++k)
      p.push_back({k * step, at(g, k * step)});
    if (top - n * step > 1e-9 * step) p.push_back({top, at(g, top)});
    return p;
  }
};

} // namespace fdem
