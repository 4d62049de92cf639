// The slope model builder as it was before general scenes (make_slope_model of fdem 1.0, copied
// verbatim apart from its namespace), so that tests can show the scene path builds the very same
// models. Test support only.
#pragma once

#include "fdem/scene/slope.hpp"

#include <algorithm>
#include <vector>

namespace legacy {

using namespace fdem;

template <class Space> rock_mass<Space> generate_scene(const slope_scene& s) {
  generation_options opt;
  opt.clip = s.clip;
  if constexpr (Space::dim == 2)
    return generate_plane_strain(s.joint_sets(), s.domain(), opt);
  else
    return generate_3d(s.joint_sets(), s.domain(), opt);
}

inline bool rests_on_support(const block_shape<plane_strain>& s, const Eigen::Vector2d& c,
                             double width, double tol) {
  for (int t : s.edge_tag)
    if (t < 0) return false;
  for (std::size_t i = 0, n = s.outline.size(); i < n; ++i) {
    const Eigen::Vector2d nb = s.outline[i] + s.outline[(i + 1) % n] - c;
    if (nb.y() < -tol || nb.x() > width + tol) return true;
  }
  return false;
}
inline bool rests_on_support(const block_shape<space_3d>& s, const Eigen::Vector3d& c, double width,
                             double tol) {
  for (const auto& f : s.body.faces)
    if (f.tag < 0) return false;
  for (const auto& f : s.body.faces) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& v : f.loop)
      centre += v;
    const Eigen::Vector3d nb = 2.0 * centre / static_cast<double>(f.loop.size()) - c;
    if (nb.z() < -tol || nb.y() > width + tol) return true;
  }
  return false;
}

template <class Space, class T = double>
slope_model<Space, T> make_slope_model(const slope_scene& scene) {
  scene.validate();
  auto rm = generate_scene<Space>(scene);
  slope_model<Space, T> sm{scene, fdem::model<Space, T>(rm, scene.density()), {}};
  auto& m = sm.model;
  m.set_gravity(Eigen::Vector3d(0, 0, -scene.gravity));
  const double tol = 1e-6 * std::min({scene.spacing[0], scene.spacing[1], scene.spacing[2]});
  const auto& g = scene.geometry;
  std::vector<int> fixed, rollers;
  for (int b = 0; b < m.num_blocks(); ++b) {
    const auto bb = shape_bounds(m.shape(b));
    const auto c = m.centroid(b);
    constexpr int iy = Space::dim == 2 ? 0 : 1, iz = Space::dim == 2 ? 1 : 2;
    sm.section_centroid.emplace_back(c(iy), c(iz));
    if (bb.lo(iz) <= tol || bb.hi(iy) >= g.width - tol ||
        rests_on_support(m.shape(b), c, g.width, tol)) {
      fixed.push_back(b);
      continue;
    }
    if constexpr (Space::dim == 3)
      if (bb.lo(0) <= tol || bb.hi(0) >= g.length_x - tol) rollers.push_back(b);
  }
  m.constrain_all(fixed, dof_all);
  if (!rollers.empty()) m.constrain_all(rollers, dof_ux);
  return sm;
}

} // namespace legacy
