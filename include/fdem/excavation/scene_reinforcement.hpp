// A scene's reinforcement on its model: the elements of its [[bolts]] tables (placed ones and
// their patterns' rows) added to the model, and a dry run of the installation stage by stage on a
// copy of the model (each stage's excavation, then the elements of that stage), so that a head
// off the rock, an element crossing no joint or a pattern off the face is refused before
// anything runs or is written, and `fdem check` can list the joints each element crosses.
#pragma once

#include "fdem/excavation/staged.hpp"
#include "fdem/reinforcement/pattern.hpp"
#include "fdem/scene/build.hpp"
#include "fdem/scene/excavation_plan.hpp"

#include <string>
#include <vector>

namespace fdem {

/// Adds the scene's elements to its model (patterns expanded on the model's blocks); throws
/// invalid_parameter naming the element or pattern.
template <class Space, class T> void add_scene_bolts(scene_model<Space, T>& sm) {
  if (sm.scene.bolts.empty()) return;
  if constexpr (Space::dim != 2) {
    throw invalid_parameter("fdem: [[bolts]]: reinforcement elements are read for plane-strain "
                            "scenes only (this scene runs in 3D)");
  } else {
    for (const auto& b : sm.scene.bolts) {
      if (b.placed) sm.model.add_reinforcement(b.element);
      for (const auto& p : b.patterns)
        for (const auto& e : expand_pattern(p, sm.model))
          sm.model.add_reinforcement(e);
    }
  }
}

/// One link as `fdem check` and the outputs describe it.
struct link_summary {
  int element = 0;
  std::string kind; ///< "crossing" or "tendon"
  int block_i = 0, block_j = 0;
  int joint_material = -1; ///< the joint set (material index) crossed; -1: a tendon
  double distance = 0;     ///< [m] from the head
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
};

/// Installs every element at its stage on a copy of the scene's model, the plan's excavation
/// made in order (stage 0: the unexcavated scene, stage k: plan stage k); returns every link
/// made, element by element. Throws invalid_parameter for an element refused at installation
/// or one whose install stage is past the plan's last stage.
template <class Space, class T>
std::vector<link_summary> dry_run_scene_bolts(const scene_model<Space, T>& sm) {
  std::vector<link_summary> out;
  if (sm.model.num_reinforcement() == 0) return out;
  const auto plan = excavation_plan_of(sm.scene);
  for (int e = 0; e < sm.model.num_reinforcement(); ++e)
    detail::require(sm.model.reinforcement(e).install_stage <= static_cast<int>(plan.size()),
                    "reinforcement install_stage", sm.model.reinforcement(e).install_stage,
                    ("is past the plan's last stage, " + std::to_string(plan.size()) +
                     " (element " + sm.model.reinforcement(e).name + ")")
                        .c_str());
  auto copy = sm;
  copy.model.install_reinforcement(0);
  for (std::size_t k = 0; k < plan.size(); ++k) {
    excavate(copy, plan[k].region);
    copy.model.install_reinforcement(static_cast<int>(k) + 1);
  }
  const auto& m = copy.model;
  for (int l = 0; l < m.num_links(); ++l) {
    link_summary s;
    s.element = m.link_element(l);
    s.kind = m.link_type(l) == link_kind::tendon ? "tendon" : "crossing";
    s.block_i = m.link_block_i(l);
    s.block_j = m.link_block_j(l);
    s.joint_material = m.link_joint(l) >= 0 ? m.contact_material(m.link_joint(l)) : -1;
    s.distance = m.link_distance(l);
    if constexpr (Space::dim == 2) s.position = m.link_position(l);
    out.push_back(s);
  }
  return out;
}

} // namespace fdem
