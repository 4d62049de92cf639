// What a scene description means before anything is built: its validation (every bad value named
// by its field), the joint sets with their plane offsets resolved, the toe, whether the scene is
// uniform along x and so which space it runs in, and whether the paper's lattice generators
// (exactly two in-plane sets, or exactly three in 3D, all persistent) can cut it.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/geometry/polygon.hpp"
#include "fdem/rockmass/joint_set.hpp"
#include "fdem/scene/scene.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace fdem {

/// Most joint sets a scene may have.
constexpr std::size_t max_scene_joint_sets = 8;

namespace detail {

/// require() with a field name built at run time ("scene.sets[2].spacing [m]").
template <class T>
void require_field(bool ok, const std::string& field, const T& value, const char* expected) {
  if (!ok) throw invalid_parameter(describe(field.c_str(), value, expected));
}

inline void validate_material(const joint_material& m, const std::string& field) {
  try {
    m.validate();
  } catch (const invalid_parameter& e) {
    throw invalid_parameter(std::string(e.what()) + " (" + field + ")");
  }
}

/// Throws unless `p` is a simple polygon with finite vertices and non-zero area, counter-clockwise
/// when `ccw`.
inline void validate_polygon(const geometry::polygon& p, const std::string& field, bool ccw) {
  require_field(p.size() >= 3, field + " vertex count", p.size(), "needs at least 3 vertices");
  require_field(p.size() <= 10000, field + " vertex count", p.size(), "must be at most 10000");
  for (std::size_t i = 0; i < p.size(); ++i)
    require_field(std::isfinite(p[i].x()) && std::isfinite(p[i].y()),
                  field + "[" + std::to_string(i) + "] (y, z) [m]",
                  std::to_string(p[i].x()) + ", " + std::to_string(p[i].y()), "must be finite");
  const double a = geometry::signed_area(p);
  require_field(ccw ? a > 0 : a != 0, field + " signed area [m^2]", a,
                ccw ? "must be > 0 (vertices counter-clockwise in (y, z), not all on a line)"
                    : "must not be 0 (vertices all on a line)");
  if (const auto d = geometry::first_simplicity_defect(p)) {
    if (d->kind == geometry::simplicity_defect::repeated_vertex)
      require_field(false, field + " edge " + std::to_string(d->i) + " length [m]", 0,
                    "must be > 0 (a repeated vertex)");
    require_field(false, field + " edges " + std::to_string(d->i) + " and " + std::to_string(d->j),
                  "cross", "must not meet: the polygon must be simple");
  }
}

} // namespace detail

/// Throws invalid_parameter naming the first bad field of `s` (e.g. "scene.sets[1].dip [rad]").
inline void validate(const scene& s) {
  using detail::require_field;
  detail::validate_polygon(s.section, "scene.section", true);
  require_field(std::isfinite(s.length_x) && s.length_x > 0, "scene.length_x [m]", s.length_x,
                "must be finite and > 0");
  require_field(!s.sets.empty() && s.sets.size() <= max_scene_joint_sets, "scene.sets count",
                s.sets.size(), "must be 1 to 8 joint sets");
  for (std::size_t k = 0; k < s.sets.size(); ++k) {
    const auto& j = s.sets[k];
    const std::string f = "scene.sets[" + std::to_string(k) + "] ('" + j.name + "').";
    require_field(std::isfinite(j.dip) && j.dip >= 0 && j.dip <= deg(90) + 1e-12, f + "dip [rad]",
                  j.dip, "must be in [0, pi/2]");
    require_field(std::isfinite(j.dip_direction), f + "dip_direction [rad]", j.dip_direction,
                  "must be finite");
    require_field(std::isfinite(j.spacing) && j.spacing > 0, f + "spacing [m]", j.spacing,
                  "must be finite and > 0");
    require_field(!std::isinf(j.offset), f + "offset [m]", j.offset,
                  "must be finite (or NaN: a plane through scene.reference)");
    detail::validate_material(j.material, f + "material");
    const auto& p = j.persistence;
    require_field(std::isfinite(p.fraction) && p.fraction > 0 && p.fraction <= 1,
                  f + "persistence.fraction", p.fraction, "must be in (0, 1]");
    require_field(std::isfinite(p.trace_length) && p.trace_length > 0,
                  f + "persistence.trace_length [m]", p.trace_length, "must be finite and > 0");
    require_field(p.layout == persistence_spec::regular || p.layout == persistence_spec::random,
                  f + "persistence.layout", static_cast<int>(p.layout),
                  "must be regular or random");
    require_field(std::isfinite(p.stagger) && p.stagger >= 0 && p.stagger <= 1,
                  f + "persistence.stagger", p.stagger, "must be in [0, 1]");
  }
  detail::validate_material(s.intact_rock, "scene.intact_rock");
  for (int d = 0; d < 3; ++d)
    require_field(!std::isinf(s.reference(d)), "scene.reference component " + std::to_string(d),
                  s.reference(d), "must be finite (or NaN: the toe)");
  require_field(std::isfinite(s.unit_weight) && s.unit_weight > 0, "scene.unit_weight [N/m^3]",
                s.unit_weight, "must be finite and > 0");
  require_field(std::isfinite(s.gravity) && s.gravity > 0, "scene.gravity [m/s^2]", s.gravity,
                "must be finite and > 0");
  require_field(std::isfinite(s.min_fraction) && s.min_fraction >= 0 && s.min_fraction < 1,
                "scene.min_fraction", s.min_fraction, "must be in [0, 1)");
  const auto& e = s.excavation;
  require_field(e.kind >= excavation_spec::none && e.kind <= excavation_spec::polygons,
                "scene.excavation.kind", static_cast<int>(e.kind),
                "must be none, vertical_columns, horizontal_layers or polygons");
  require_field(std::isfinite(e.step) && e.step > 0, "scene.excavation.step [m]", e.step,
                "must be finite and > 0");
  require_field(std::isfinite(e.max_depth) && e.max_depth >= 0, "scene.excavation.max_depth [m]",
                e.max_depth, "must be finite and >= 0 (0: as deep as the procedure goes)");
  require_field(std::isfinite(e.final_depth) && e.final_depth >= 0,
                "scene.excavation.final_depth [m]", e.final_depth, "must be finite and >= 0");
  if (e.kind == excavation_spec::horizontal_layers)
    require_field(e.final_depth > 0, "scene.excavation.final_depth [m]", e.final_depth,
                  "must be > 0 for horizontal layers (the depth whose face is cut)");
  if (e.kind == excavation_spec::polygons) {
    require_field(!e.stage_polygons.empty(), "scene.excavation.stage_polygons count",
                  e.stage_polygons.size(), "must be >= 1 for a polygon excavation");
    require_field(e.stage_depths.size() == e.stage_polygons.size(),
                  "scene.excavation.stage_depths count", e.stage_depths.size(),
                  "must be one depth label per stage polygon");
    require_field(e.max_depth == 0 || e.stage_depths.empty() ||
                      e.max_depth >= e.stage_depths.front() - 1e-9,
                  "scene.excavation.max_depth [m]", e.max_depth,
                  "must be 0 or at least the first stage's depth label (no stage would run)");
    for (std::size_t k = 0; k < e.stage_polygons.size(); ++k) {
      detail::validate_polygon(e.stage_polygons[k],
                               "scene.excavation.stage_polygons[" + std::to_string(k) + "]", false);
      const double d = e.stage_depths[k];
      require_field(std::isfinite(d) && d >= 0 && (k == 0 || d > e.stage_depths[k - 1]),
                    "scene.excavation.stage_depths[" + std::to_string(k) + "] [m]", d,
                    "must be finite, >= 0 and larger than the previous stage's");
    }
  }
  const auto& v = s.solver;
  require_field(v.law == solver_spec::mohr_coulomb || v.law == solver_spec::elastic,
                "scene.solver.law", static_cast<int>(v.law), "must be mohr_coulomb or elastic");
  require_field(v.damping >= solver_spec::local && v.damping <= solver_spec::adaptive,
                "scene.solver.damping", static_cast<int>(v.damping),
                "must be local, kinetic, viscous, none or adaptive");
  if (v.damping == solver_spec::local)
    require_field(std::isfinite(v.damping_coefficient) && v.damping_coefficient >= 0 &&
                      v.damping_coefficient < 1,
                  "scene.solver.damping_coefficient", v.damping_coefficient,
                  "must be in [0, 1) for local damping (Cundall's alpha)");
  if (v.damping == solver_spec::viscous)
    require_field(std::isfinite(v.damping_coefficient) && v.damping_coefficient >= 0,
                  "scene.solver.damping_coefficient [1/s]", v.damping_coefficient,
                  "must be finite and >= 0 for viscous damping");
  if (v.damping == solver_spec::adaptive)
    require_field(std::isfinite(v.damping_coefficient) && v.damping_coefficient > 0 &&
                      v.damping_coefficient <= 2,
                  "scene.solver.damping_coefficient", v.damping_coefficient,
                  "must be in (0, 2] for adaptive damping (the fraction of critical damping)");
  require_field(v.lump_rule >= solver_spec::corner && v.lump_rule <= solver_spec::centre,
                "scene.solver.lump_rule", static_cast<int>(v.lump_rule),
                "must be corner, gauss or centre");
  try {
    v.relax.validate();
  } catch (const invalid_parameter& ex) {
    throw invalid_parameter(std::string(ex.what()) + " (scene.solver.relax)");
  }
  try {
    v.start.validate();
  } catch (const invalid_parameter& ex) {
    throw invalid_parameter(std::string(ex.what()) + " (scene.solver)");
  }
  require_field(std::isfinite(s.search.step) && s.search.step > 0, "scene.search.step [m]",
                s.search.step, "must be finite and > 0");
  require_field(std::isfinite(s.search.resolution) && s.search.resolution > 0,
                "scene.search.resolution [m]", s.search.resolution, "must be finite and > 0");
  require_field(std::isfinite(s.search.min_failure_volume) && s.search.min_failure_volume >= 0,
                "scene.search.min_failure_volume [m^3]", s.search.min_failure_volume,
                "must be finite and >= 0 (0: every failure counts)");
  require_field(s.search.march_back >= 0, "scene.search.march_back", s.search.march_back,
                "must be >= 0");
  require_field(s.dimension >= dimension_choice::automatic &&
                    s.dimension <= dimension_choice::three_d,
                "scene.dimension", static_cast<int>(s.dimension),
                "must be automatic, plane_strain or three_d");
  if (s.slope) s.slope->validate();
}

/// The toe: the section's front vertex (smallest y), the highest of them if the front is a
/// vertical edge (Fig. 2: (0, base)), as (x, y, z) with x = 0.
inline Eigen::Vector3d scene_toe(const scene& s) {
  detail::require(!s.section.empty(), "scene.section vertex count", 0, "needs at least 3 vertices");
  geometry::vec2 toe = s.section[0];
  for (const auto& v : s.section)
    if (v.x() < toe.x() || (v.x() == toe.x() && v.y() > toe.y())) toe = v;
  return {0.0, toe.x(), toe.y()};
}

/// Where planes with a NaN offset pass: scene.reference, its NaN components from the toe.
inline Eigen::Vector3d scene_reference(const scene& s) {
  const Eigen::Vector3d toe = scene_toe(s);
  Eigen::Vector3d r = s.reference;
  for (int d = 0; d < 3; ++d)
    if (std::isnan(r(d))) r(d) = toe(d);
  return r;
}

/// The scene's joint sets as generator input, in scene order (face tag k is set k), offsets
/// resolved.
inline std::vector<joint_set> scene_joint_sets(const scene& s) {
  const Eigen::Vector3d ref = scene_reference(s);
  std::vector<joint_set> out;
  for (const auto& j : s.sets) {
    joint_set js;
    js.dip_direction = j.dip_direction;
    js.dip = j.dip;
    js.spacing = j.spacing;
    js.material = j.material;
    js.name = j.name;
    js.offset = std::isnan(j.offset) ? js.offset_through(ref) : j.offset;
    out.push_back(js);
  }
  return out;
}

namespace detail {
/// |n_x| of a set's normal within this of 1: the planes are normal to x (parallel to the
/// section); within this of 0: they contain the x axis (strike along x). The lattice
/// generators use the same bounds.
constexpr double along_x_tolerance = 1e-9;
inline bool normal_to_x(const joint_set& j) {
  return std::abs(std::abs(j.normal().x()) - 1.0) < along_x_tolerance;
}
inline bool contains_x(const joint_set& j) { return std::abs(j.normal().x()) < along_x_tolerance; }
} // namespace detail

/// Uniform along x: every set normal to x (parallel to the section, so no cut in plane strain)
/// or containing the x axis (its traces then run along x too, see persistence in
/// fdem/rockmass/cut.hpp). Plane strain holds then.
inline bool uniform_along_x(const scene& s) {
  for (const auto& j : scene_joint_sets(s))
    if (!detail::normal_to_x(j) && !detail::contains_x(j)) return false;
  return true;
}

/// Whether the scene runs in plane strain: scene.dimension, `automatic` taking plane strain
/// when uniform along x. A plane-strain request on a scene that is not uniform is refused.
inline bool runs_plane_strain(const scene& s) {
  const bool uniform = uniform_along_x(s);
  if (s.dimension == dimension_choice::plane_strain) {
    if (!uniform) {
      std::string bad;
      const auto sets = scene_joint_sets(s);
      for (std::size_t k = 0; k < sets.size(); ++k)
        if (!detail::normal_to_x(sets[k]) && !detail::contains_x(sets[k]))
          bad += (bad.empty() ? "" : ", ") + std::to_string(k) + " ('" + sets[k].name + "')";
      throw invalid_parameter("fdem: scene.dimension = plane_strain is invalid: the scene is not "
                              "uniform along x (joint set " +
                              bad +
                              " neither normal to x nor containing the x axis): use three_d or "
                              "automatic");
    }
    return true;
  }
  return s.dimension == dimension_choice::automatic && uniform;
}

/// Whether the paper's lattice generators cut this scene in `plane_strain_model` (else the
/// general cutter does): all persistent, exactly two sets cutting the section and the others
/// normal to x (plane strain) or exactly three sets (3D), linearly independent, and a convex
/// section when clipping.
inline bool lattice_scene(const scene& s, bool plane_strain_model) {
  const auto sets = scene_joint_sets(s);
  if (s.clip && !geometry::is_convex_ccw(s.section)) return false;
  std::vector<std::size_t> cutting;
  for (std::size_t k = 0; k < sets.size(); ++k) {
    if (plane_strain_model && detail::normal_to_x(sets[k])) continue;
    if (!s.sets[k].persistence.persistent()) return false;
    cutting.push_back(k);
  }
  if (plane_strain_model) {
    if (cutting.size() != 2) return false;
    const Eigen::Vector3d a = sets[cutting[0]].normal(), b = sets[cutting[1]].normal();
    return std::abs(a.y() * b.z() - a.z() * b.y()) > 1e-6;
  }
  if (cutting.size() != 3) return false;
  Eigen::Matrix3d m;
  for (int k = 0; k < 3; ++k)
    m.row(k) = sets[static_cast<std::size_t>(k)].normal().transpose();
  return std::abs(m.determinant()) > 1e-6;
}

/// The smallest spacing of the sets [m] (the stage failure distance is a tenth of it).
inline double min_spacing(const scene& s) {
  double m = 1e300;
  for (const auto& j : s.sets)
    m = std::min(m, j.spacing);
  return m;
}

} // namespace fdem
