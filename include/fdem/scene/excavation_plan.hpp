// Excavation of a general scene (scene.excavation): vertical columns and horizontal layers on any
// section, measured from the toe along the ground profile, or explicit polygons per stage. The
// paper presets (scene.slope set) use excavation_procedure's own expressions.
//
// The ground profile is the section's upper envelope z_g(y). Vertical columns advance a vertical
// face from the toe (y_t, z_t), the floor staying at z_t; the face at y_face stands as high as
// the highest ground in front of it, so the depth of a face position is
// D(y_face) = max over y_t <= y <= y_face of z_g(y) - z_t, and the face for a depth D is the first
// y where the ground reaches z_t + D. On a slope rising all the way this is the face height; on
// a benched profile a depth at a bench's level puts the face at the bench's inner corner (the
// bench in front is taken with the lower face). Horizontal layers stand the face where columns
// would put it for `final_depth` and lower the floor from z_t + final_depth.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/geometry/polygon.hpp"
#include "fdem/scene/excavation_procedure.hpp"
#include "fdem/scene/resolve.hpp"
#include "fdem/scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace fdem {

/// The region a scene stage removes: blocks whose section centroid lies in the cut box (in
/// front of the face, above the floor) or in any of the polygons.
struct stage_region {
  cut box{-1e300, 1e300}; ///< the default removes nothing
  std::vector<geometry::polygon> polygons;
  bool contains(const Eigen::Vector2d& yz) const {
    if (box.contains(yz)) return true;
    for (const auto& p : polygons)
      if (geometry::contains(p, yz)) return true;
    return false;
  }
};

/// One stage of a scene's plan: its depth label and region.
struct scene_stage {
  double depth = 0.0;
  stage_region region{};
};
using scene_plan = std::vector<scene_stage>;

/// The section's upper envelope as a polyline from front to back: (y, z) points in order of y,
/// a vertical step appearing as two points at the same y.
inline std::vector<geometry::vec2> ground_profile(const geometry::polygon& section) {
  std::vector<double> ys;
  for (const auto& v : section)
    ys.push_back(v.x());
  std::sort(ys.begin(), ys.end());
  ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
  std::vector<geometry::vec2> out;
  const std::size_t n = section.size();
  for (std::size_t i = 0; i + 1 < ys.size(); ++i) {
    const double y0 = ys[i], y1 = ys[i + 1], mid = 0.5 * (y0 + y1);
    // The top edge over (y0, y1): no vertex lies strictly between, so it is one edge.
    double best = -1e300, z0 = 0, z1 = 0;
    for (std::size_t e = 0; e < n; ++e) {
      const auto& a = section[e];
      const auto& b = section[(e + 1) % n];
      if (std::min(a.x(), b.x()) > mid || std::max(a.x(), b.x()) < mid || a.x() == b.x()) continue;
      auto z = [&](double y) { return a.y() + (b.y() - a.y()) * (y - a.x()) / (b.x() - a.x()); };
      if (z(mid) > best) {
        best = z(mid);
        z0 = z(y0);
        z1 = z(y1);
      }
    }
    if (out.empty() || out.back().x() != y0 || out.back().y() != z0) out.emplace_back(y0, z0);
    out.emplace_back(y1, z1);
  }
  return out;
}

namespace detail {

/// The first y at which the ground reaches `z` walking back from the front, or NaN.
inline double first_reaching(const std::vector<geometry::vec2>& g, double z) {
  if (g.empty()) return NAN;
  if (g.front().y() >= z) return g.front().x();
  for (std::size_t i = 0; i + 1 < g.size(); ++i) {
    const auto& p = g[i];
    const auto& q = g[i + 1];
    if (q.y() >= z && p.y() < z)
      return q.x() == p.x() ? p.x() : p.x() + (q.x() - p.x()) * (z - p.y()) / (q.y() - p.y());
  }
  return NAN;
}

inline double ground_height(const scene& s) {
  double top = -1e300;
  for (const auto& p : ground_profile(s.section))
    top = std::max(top, p.y());
  return top - scene_toe(s).z();
}

} // namespace detail

/// The deepest depth the scene's excavation reaches [m]: the procedure's (the ground's highest
/// point above the toe for columns, the final depth for layers, the last label for polygons,
/// 0 for none), capped by excavation.max_depth when that is set (polygons: the deepest label not
/// deeper than it).
inline double excavation_max_depth(const scene& s) {
  const auto& e = s.excavation;
  double top = 0;
  switch (e.kind) {
  case excavation_spec::none:
    return 0.0;
  case excavation_spec::vertical_columns:
    top = s.slope ? excavation_procedure::vertical().max_depth(*s.slope) : detail::ground_height(s);
    break;
  case excavation_spec::horizontal_layers:
    top = e.final_depth;
    break;
  case excavation_spec::polygons:
    top = e.stage_depths.empty() ? 0.0 : e.stage_depths.back();
    break;
  }
  if (e.kind == excavation_spec::polygons && e.max_depth > 0) {
    double kept = 0.0;
    for (const double d : e.stage_depths)
      if (d <= e.max_depth + 1e-9) kept = d;
    return kept;
  }
  return e.max_depth > 0 ? std::min(e.max_depth, top) : top;
}

/// The region removed once the scene's excavation has reached `depth` (see the file comment).
/// Throws for a depth outside [0, the procedure's deepest].
inline stage_region excavation_region(const scene& s, double depth) {
  const auto& e = s.excavation;
  detail::require(std::isfinite(depth) && depth >= 0, "excavation depth [m]", depth,
                  "must be finite and >= 0");
  stage_region r;
  if (e.kind == excavation_spec::none) return r;
  if (e.kind == excavation_spec::polygons) {
    for (std::size_t k = 0; k < e.stage_polygons.size(); ++k)
      if (k < e.stage_depths.size() && e.stage_depths[k] <= depth + 1e-9)
        r.polygons.push_back(e.stage_polygons[k]);
    return r;
  }
  if (s.slope) {
    const auto proc = e.kind == excavation_spec::vertical_columns
                          ? excavation_procedure::vertical()
                          : excavation_procedure::horizontal(e.final_depth);
    r.box = proc.at(*s.slope, depth);
    return r;
  }
  const double h = detail::ground_height(s);
  const double z_toe = scene_toe(s).z();
  const auto ground = ground_profile(s.section);
  if (e.kind == excavation_spec::vertical_columns) {
    detail::require(
        depth <= h * (1 + 1e-12), "excavation depth [m]", depth,
        ("is outside the domain: the ground rises " + std::to_string(h) + " m above the toe")
            .c_str());
    r.box = {detail::first_reaching(ground, z_toe + std::min(depth, h)), z_toe};
    return r;
  }
  detail::require(e.final_depth > 0 && e.final_depth <= h * (1 + 1e-12),
                  "scene.excavation.final_depth [m]", e.final_depth,
                  ("is outside the domain: must be in (0, " + std::to_string(h) + "]").c_str());
  detail::require(depth <= e.final_depth * (1 + 1e-12), "excavation depth [m]", depth,
                  "exceeds the horizontal-layer procedure's final depth");
  r.box = {detail::first_reaching(ground, z_toe + std::min(e.final_depth, h)),
           z_toe + e.final_depth - depth};
  return r;
}

/// The scene's stages: every excavation.step metres of depth up to excavation_max_depth (the
/// last one at that depth), or one stage per polygon with its label (those not deeper than
/// excavation.max_depth when that is set).
inline scene_plan excavation_plan_of(const scene& s) {
  validate(s);
  const auto& e = s.excavation;
  scene_plan p;
  if (e.kind == excavation_spec::none) return p;
  if (e.kind == excavation_spec::polygons) {
    for (const double d : e.stage_depths)
      if (e.max_depth <= 0 || d <= e.max_depth + 1e-9) p.push_back({d, excavation_region(s, d)});
    return p;
  }
  const double top = excavation_max_depth(s);
  detail::require(top / e.step <= max_excavation_stages, "scene.excavation.step [m]", e.step,
                  "gives more than 1e5 stages (max_excavation_stages): use a larger step");
  const int n = static_cast<int>(std::floor(top / e.step + 1e-9));
  for (int k = 1; k <= n; ++k)
    p.push_back({k * e.step, excavation_region(s, k * e.step)});
  if (top - n * e.step > 1e-9 * e.step) p.push_back({top, excavation_region(s, top)});
  return p;
}

} // namespace fdem
