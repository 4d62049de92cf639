// The effects a scene calls for (water in the joints, a pseudo-static earthquake, surcharge),
// kept in its options under "water", "seismic" and "loads", and applied to its model at the start
// of each stage. A scene that calls for none is never touched: it runs today's code.
#pragma once

#include "fdem/effects/apply_effects.hpp"
#include "fdem/effects/joint_water.hpp"
#include "fdem/effects/pseudo_static.hpp"
#include "fdem/effects/surcharge.hpp"
#include "fdem/scene/excavation_plan.hpp"
#include "fdem/scene/scene.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace fdem {

/// The option names the scene's effects are kept under (scene.options).
namespace scene_effect_names {
inline constexpr const char* water = "water";
inline constexpr const char* seismic = "seismic";
inline constexpr const char* loads = "loads";
} // namespace scene_effect_names

inline const joint_water* scene_water(const scene& s) {
  return s.options.find<joint_water>(scene_effect_names::water);
}
inline const pseudo_static* scene_seismic(const scene& s) {
  return s.options.find<pseudo_static>(scene_effect_names::seismic);
}
/// One surcharge per [[loads]] entry (each with its own from_stage).
inline const std::vector<surcharge>* scene_loads(const scene& s) {
  return s.options.find<std::vector<surcharge>>(scene_effect_names::loads);
}
inline bool scene_has_effects(const scene& s) {
  return scene_water(s) || scene_seismic(s) || scene_loads(s);
}

/// The stage index effects count from_stage in for a stage at `depth`: 0 for the unexcavated
/// scene, else 1 + the plan's stages shallower than `depth` (a search's stage between two plan
/// depths counts as the deeper one).
inline int scene_stage_index(const scene& s, double depth) {
  if (!(depth > 0)) return 0;
  int k = 0;
  for (const auto& st : excavation_plan_of(s))
    if (st.depth < depth - 1e-9) ++k;
  return k + 1;
}

/// Faces free water does not reach: those on the section's bounding box bottom and back (and the
/// 3D slab's sides), rock outside the model.
inline std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&)>
scene_closed_faces(const scene& s) {
  double y_max = -HUGE_VAL, z_min = HUGE_VAL, extent = 0;
  for (const auto& v : s.section) {
    y_max = std::max(y_max, v.x());
    z_min = std::min(z_min, v.y());
  }
  for (const auto& v : s.section)
    extent = std::max({extent, std::abs(v.x() - y_max), std::abs(v.y() - z_min)});
  const double tol = 1e-9 * std::max(extent, 1.0), lx = s.length_x;
  return [=](const Eigen::Vector3d& c, const Eigen::Vector3d& n) {
    return (n.z() < -0.5 && c.z() <= z_min + tol) || (n.y() > 0.5 && c.y() >= y_max - tol) ||
           (n.x() < -0.5 && c.x() <= tol) || (n.x() > 0.5 && c.x() >= lx - tol);
  };
}

/// The scene's effects as apply_effects takes them (an absent one: none).
struct scene_effect_set {
  std::optional<joint_water> water;
  std::optional<pseudo_static> seismic;
  std::vector<surcharge> loads;
};
inline scene_effect_set scene_effects_of(const scene& s) {
  scene_effect_set e;
  if (const auto* w = scene_water(s)) e.water = *w;
  if (const auto* q = scene_seismic(s)) e.seismic = *q;
  if (const auto* l = scene_loads(s)) e.loads = *l;
  return e;
}

/// Sets the scene's effects of the stage at `depth` as `m`'s loads (apply_effects); nothing for
/// a scene without effects.
template <class Model> effects_report apply_scene_effects(Model& m, const scene& s, double depth) {
  if (!scene_has_effects(s)) return {};
  const auto e = scene_effects_of(s);
  return apply_effects(m, scene_stage_index(s, depth), e.water, e.seismic, e.loads);
}

/// The loads every effect of the scene would put on `m` as it stands, every from_stage reached,
/// without touching `m`: `fdem check`'s view of what each load and the water touch.
template <class Model> effects_report scene_effect_report(const Model& m, const scene& s) {
  effects_report report;
  if (!scene_has_effects(s)) return report;
  const auto e = scene_effects_of(s);
  effect_loads(m, std::numeric_limits<int>::max() / 2, report, e.water, e.seismic, e.loads);
  return report;
}

} // namespace fdem
