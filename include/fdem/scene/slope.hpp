// Rock-slope scenes (docs/MODEL.md sect. 6, the paper's Figs. 2 and 10): the cross-section, the
// three joint sets from the joint inclination theta, materials, boundary conditions, and the model
// built from one description either in plane strain (the default where the scene is uniform
// along x) or in 3D.
#pragma once

#include "fdem/blocks/space.hpp"
#include "fdem/contact/lump_rule.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/model/model.hpp"
#include "fdem/rockmass/domain.hpp"
#include "fdem/rockmass/generate.hpp"
#include "fdem/rockmass/joint_set.hpp"
#include "fdem/rockmass/material.hpp"
#include "fdem/scene/build.hpp"
#include "fdem/scene/scene.hpp"
#include "fdem/scene/slope_geometry.hpp"

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace fdem {

/// A jointed slope: geometry, the three joint sets of Sect. 3.1 (set 1 dips at theta out of
/// the face, set 2 is perpendicular to it, set 3 is vertical and normal to x), each set's
/// material (a weak joint or bonded intact rock), spacings and unit weight.
struct slope_scene {
  slope_geometry geometry{};
  double theta = deg(65);                       ///< dip of set 1 [rad]
  std::array<double, 3> spacing{2.0, 2.0, 2.0}; ///< [m]
  std::array<joint_material, 3> materials{paper_joint(), paper_intact_rock(), paper_intact_rock()};
  /// Offsets of the sets' planes [m]: by default a plane of sets 1 and 2 passes through the toe.
  std::array<double, 3> offsets{NAN, NAN, 0.0};
  double unit_weight = 26.46e3; ///< gamma [N/m^3]
  double gravity = 9.81;        ///< [m/s^2]
  bool clip = false;            ///< clip boundary cells to the section (else keep by centroid)

  double density() const { return unit_weight / gravity; }

  void validate() const {
    geometry.validate();
    detail::require(std::isfinite(theta) && theta > 0 && theta < deg(90), "slope theta [rad]",
                    theta, "must be in (0, pi/2)");
    detail::require_positive("slope unit weight [N/m^3]", unit_weight);
    detail::require_positive("slope gravity [m/s^2]", gravity);
    for (std::size_t k = 0; k < 3; ++k) {
      detail::require_positive("slope spacing [m]", spacing[k]);
      // NaN is the default (a plane through the toe); an infinite offset is never meant.
      detail::require(!std::isinf(offsets[k]), "slope offset [m]", offsets[k],
                      "must be finite (or NaN: a plane through the toe)");
      materials[k].validate();
    }
  }

  /// The three joint sets in the docs/MODEL.md frame: psi 270 deg / theta, 90 deg / 90 deg - theta,
  /// 0 / 90 deg.
  std::vector<joint_set> joint_sets() const {
    validate();
    const std::array<double, 3> psi{deg(270), deg(90), 0.0};
    const std::array<double, 3> dip{theta, deg(90) - theta, deg(90)};
    const std::array<const char*, 3> names{"set1", "set2", "set3"};
    std::vector<joint_set> sets;
    const Eigen::Vector3d toe(0.0, 0.0, geometry.base);
    for (std::size_t k = 0; k < 3; ++k) {
      joint_set s;
      s.dip_direction = psi[k];
      s.dip = dip[k];
      s.spacing = spacing[k];
      s.material = materials[k];
      s.name = names[k];
      s.offset = std::isnan(offsets[k]) ? s.offset_through(toe) : offsets[k];
      sets.push_back(s);
    }
    return sets;
  }
  prism_domain domain() const { return {geometry.section(), geometry.length_x}; }
  /// Uniform along x: set 3 is normal to x and the domain is a prism, so plane strain holds.
  bool uniform_along_x() const { return std::abs(joint_sets()[2].normal().x()) > 1 - 1e-12; }
};

/// A slope model with what the excavation layer needs to know about it.
template <class Space, class T = double> struct slope_model {
  slope_scene scene;
  fdem::model<Space, T> model;
  /// Block centroids in the cross-section (y, z), for excavation regions.
  std::vector<Eigen::Vector2d> section_centroid;
};

/// The slope as a general scene: its section, the three sets with their offsets resolved,
/// materials, unit weight, clipping, the default boundary conditions (bottom and back fixed,
/// x sides on rollers) and `slope` set, so that excavation regions and the LEM use the slope
/// geometry's own expressions. Built, it gives make_slope_model's model bit for bit.
inline scene to_scene(const slope_scene& s) {
  s.validate();
  scene out;
  out.name = "slope";
  out.section = s.geometry.section();
  out.length_x = s.geometry.length_x;
  for (const auto& j : s.joint_sets()) {
    scene_joint_set sj;
    sj.name = j.name;
    sj.dip = j.dip;
    sj.dip_direction = j.dip_direction;
    sj.spacing = j.spacing;
    sj.offset = j.offset;
    sj.material = j.material;
    out.sets.push_back(sj);
  }
  out.unit_weight = s.unit_weight;
  out.gravity = s.gravity;
  out.clip = s.clip;
  out.min_fraction = generation_options{}.min_fraction;
  out.slope = s.geometry;
  return out;
}

/// Builds the scene's model in `Space` with boundary conditions: blocks touching the bottom or
/// the back boundary, or resting on it (a whole cell whose neighbour cell across a face lies
/// below z = 0 or behind y = Y_L), are fixed; in 3D, blocks touching x = 0 or x = X_L are
/// rollers (u_x = 0). The same model as build_scene_model(to_scene(scene)).
template <class Space, class T = double, class Rule = corner_rule>
slope_model<Space, T> make_slope_model(const slope_scene& scene, const Rule& rule = Rule{}) {
  scene.validate();
  if constexpr (Space::dim == 2)
    detail::require(scene.uniform_along_x(), "slope set 3 normal x", 0,
                    "the scene is not uniform along x: build the 3D model");
  auto sm = build_scene_model<Space, T>(to_scene(scene), rule);
  return {scene, std::move(sm.model), std::move(sm.section_centroid)};
}

/// The block whose shape contains the cross-section point (y, z) (and x, in 3D), or -1.
template <class Space, class T> int find_block(const model<Space, T>& m, const Eigen::Vector3d& p) {
  for (int b = 0; b < m.num_blocks(); ++b) {
    if constexpr (Space::dim == 2) {
      if (geometry::contains(m.shape(b).outline, {p.y(), p.z()})) return b;
    } else {
      bool inside = true;
      for (const auto& f : m.shape(b).body.faces)
        if (f.normal.dot(p) > f.offset + 1e-9) {
          inside = false;
          break;
        }
      if (inside) return b;
    }
  }
  return -1;
}

} // namespace fdem
