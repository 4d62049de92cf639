// Rock-slope scenes (MODEL.md sect. 6, the paper's Figs. 2 and 10): the cross-section, the three
// joint sets from the joint inclination theta, materials, boundary conditions, and the model
// built from one description either in plane strain (the default where the scene is uniform
// along x) or in 3D.
#pragma once

#include "fdem/blocks/space.hpp"
#include "fdem/contact/lump_rule.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/lem/plane_failure.hpp"
#include "fdem/model/model.hpp"
#include "fdem/rockmass/domain.hpp"
#include "fdem/rockmass/generate.hpp"
#include "fdem/rockmass/joint_set.hpp"
#include "fdem/rockmass/material.hpp"

#include <array>
#include <cmath>
#include <string>
#include <vector>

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

  /// The three joint sets in the MODEL.md frame: psi 270 deg / theta, 90 deg / 90 deg - theta,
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
      s.offset = std::isnan(offsets[k]) ? s.normal().dot(toe) : offsets[k];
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

namespace detail {

template <class Space> rock_mass<Space> generate_scene(const slope_scene& s) {
  generation_options opt;
  opt.clip = s.clip;
  if constexpr (Space::dim == 2)
    return generate_plane_strain(s.joint_sets(), s.domain(), opt);
  else
    return generate_3d(s.joint_sets(), s.domain(), opt);
}

/// Whether a whole lattice cell (every face a joint face) has a neighbour cell below the bottom
/// (z < 0) or behind the back boundary (y > width). Such a neighbour was dropped by the domain,
/// so the cell rests on the boundary even when it does not touch it: keep-by-centroid leaves a
/// jagged bottom row where a column's lowest cell can hang up to a cell height above z = 0 with
/// nothing under it. The neighbour across a face of a parallelogram / parallelepiped centred at
/// c is centred at c + 2 (face centre - c).
inline bool rests_on_support(const block_shape<plane_strain>& s, const Eigen::Vector2d& c,
                             double width, double tol) {
  for (int t : s.edge_tag)
    if (t < 0) return false; // a clipped or free edge: not a whole cell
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

} // namespace detail

/// Builds the scene's model in `Space` with boundary conditions: blocks touching the bottom or
/// the back boundary, or resting on it (a whole cell whose neighbour cell across a face lies
/// below z = 0 or behind y = Y_L), are fixed; in 3D, blocks touching x = 0 or x = X_L are
/// rollers (u_x = 0).
template <class Space, class T = double, class Rule = corner_rule>
slope_model<Space, T> make_slope_model(const slope_scene& scene, const Rule& rule = Rule{}) {
  scene.validate();
  if constexpr (Space::dim == 2)
    detail::require(scene.uniform_along_x(), "slope set 3 normal x", 0,
                    "the scene is not uniform along x: build the 3D model");
  auto rm = detail::generate_scene<Space>(scene);
  detail::require(!rm.blocks.empty(), "slope block count", 0, "the scene produced no blocks");
  slope_model<Space, T> sm{scene, fdem::model<Space, T>(rm, scene.density(), rule), {}};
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
        detail::rests_on_support(m.shape(b), c, g.width, tol)) {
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
