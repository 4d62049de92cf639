// Building a scene's model: blocks from the lattice generators where the scene is the paper's
// lattice case (so the paper presets give the very blocks they always had), from the general
// cutter otherwise; materials; gravity; boundary conditions by side.
#pragma once

#include "fdem/blocks/space.hpp"
#include "fdem/contact/lump_rule.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/model/model.hpp"
#include "fdem/rockmass/cut.hpp"
#include "fdem/rockmass/domain.hpp"
#include "fdem/rockmass/generate.hpp"
#include "fdem/scene/resolve.hpp"
#include "fdem/scene/scene.hpp"

#include <map>
#include <vector>

namespace fdem {

/// A scene's model with what the excavation layer needs to know about it.
template <class Space, class T = double> struct scene_model {
  fdem::scene scene;
  fdem::model<Space, T> model;
  /// Block centroids in the cross-section (y, z), for excavation regions.
  std::vector<Eigen::Vector2d> section_centroid;
  /// Cut by the lattice generators (whole lattice cells; materials are the sets' only) rather
  /// than the general cutter (materials: the sets' then scene.intact_rock).
  bool lattice = false;
};

/// The generated blocks of a scene in `Space` and their materials (`materials[tag]`; untagged
/// faces take the last one), before any model is built.
template <class Space> struct scene_blocks {
  rock_mass<Space> blocks;
  std::vector<joint_material> materials;
  bool lattice = false;
};

/// Cuts the scene into blocks in `Space`. A plane-strain cut of a scene that is not uniform
/// along x is refused. A block count over the memory budget is refused before allocating.
template <class Space> scene_blocks<Space> generate_scene_blocks(const scene& s) {
  validate(s);
  constexpr bool ps = Space::dim == 2;
  if constexpr (ps) {
    if (!uniform_along_x(s)) {
      scene probe = s;
      probe.dimension = dimension_choice::plane_strain;
      runs_plane_strain(probe); // throws, naming the sets that break the uniformity
    }
  }
  scene_blocks<Space> out;
  const auto sets = scene_joint_sets(s);
  const prism_domain domain{s.section, s.length_x};
  for (const auto& j : sets)
    out.materials.push_back(j.material);
  out.lattice = lattice_scene(s, ps);
  if (out.lattice) {
    generation_options opt;
    opt.clip = s.clip;
    opt.min_fraction = s.min_fraction;
    if constexpr (ps)
      out.blocks = generate_plane_strain(sets, domain, opt);
    else
      out.blocks = generate_3d(sets, domain, opt);
  } else {
    out.materials.push_back(s.intact_rock);
    cut_sets cs;
    cs.sets = sets;
    for (const auto& j : s.sets)
      cs.persistence.push_back(j.persistence);
    cs.intact_tag = static_cast<int>(sets.size());
    cut_options opt;
    opt.clip = s.clip;
    opt.min_fraction = s.min_fraction;
    opt.anchor = scene_reference(s);
    if constexpr (ps)
      out.blocks = cut_plane_strain(cs, domain, opt);
    else
      out.blocks = cut_3d(cs, domain, opt);
  }
  detail::require(!out.blocks.blocks.empty(), "scene block count", 0,
                  "the scene produced no blocks");
  return out;
}

/// What a scene would cost, before anything is cut: the space it runs in, which cutter, and
/// the block count the memory budget is checked against (an estimate: the lattice's cells
/// over the domain, or the plane arrangement's pieces, with 10 % margin) and its bytes.
struct scene_estimate {
  bool plane_strain = true;
  bool lattice = false;
  double blocks = 0;
  double bytes = 0;
};

inline scene_estimate estimate_scene(const scene& s) {
  validate(s);
  scene_estimate e;
  e.plane_strain = runs_plane_strain(s);
  e.lattice = lattice_scene(s, e.plane_strain);
  const auto sets = scene_joint_sets(s);
  const prism_domain domain{s.section, s.length_x};
  std::vector<std::size_t> cutting;
  for (std::size_t k = 0; k < sets.size(); ++k)
    if (!e.plane_strain || !detail::normal_to_x(sets[k])) cutting.push_back(k);
  const std::size_t pieces = s.clip ? convex_pieces(s.section, 0).size() : 1;
  e.blocks = detail::estimated_pieces(sets, cutting, domain, !e.plane_strain, pieces);
  e.bytes = e.blocks * (e.plane_strain ? detail::bytes_per_block<plane_strain>()
                                       : detail::bytes_per_block<space_3d>());
  return e;
}

namespace detail {

/// Sides a whole lattice cell (every face a joint face) rests on without touching: its
/// neighbour cell across a face lies below the bottom (bit 1) or behind the back (bit 2). Such a
/// neighbour was dropped by keep-by-centroid, which leaves a jagged bottom row where a column's
/// lowest cell can hang up to a cell height above the bottom with nothing under it. The
/// neighbour across a face of a parallelogram / parallelepiped centred at c is centred at
/// c + 2 (face centre - c).
inline unsigned lattice_support(const block_shape<plane_strain>& s, const Eigen::Vector2d& c,
                                double z_min, double y_max, double tol) {
  for (int t : s.edge_tag)
    if (t < 0) return 0; // a clipped or free edge: not a whole cell
  unsigned sides = 0;
  for (std::size_t i = 0, n = s.outline.size(); i < n; ++i) {
    const Eigen::Vector2d nb = s.outline[i] + s.outline[(i + 1) % n] - c;
    if (nb.y() < z_min - tol) sides |= 1u;
    if (nb.x() > y_max + tol) sides |= 2u;
  }
  return sides;
}
inline unsigned lattice_support(const block_shape<space_3d>& s, const Eigen::Vector3d& c,
                                double z_min, double y_max, double tol) {
  for (const auto& f : s.body.faces)
    if (f.tag < 0) return 0;
  unsigned sides = 0;
  for (const auto& f : s.body.faces) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& v : f.loop)
      centre += v;
    const Eigen::Vector3d nb = 2.0 * centre / static_cast<double>(f.loop.size()) - c;
    if (nb.z() < z_min - tol) sides |= 1u;
    if (nb.y() > y_max + tol) sides |= 2u;
  }
  return sides;
}

/// The DOFs a side of `kind` holds: all (fixed), the one normal to it (roller) or none.
inline unsigned side_dofs(boundary_kind kind, unsigned normal) {
  return kind == boundary_kind::fixed ? dof_all : kind == boundary_kind::roller ? normal : 0u;
}

} // namespace detail

/// Applies the scene's boundary conditions by side of the section's bounding box: a block
/// touching a side (its bounds within 1e-6 of the smallest spacing of it) gets that side's DOFs
/// (boundary_spec), and on the lattice path a whole cell resting on the bottom or the back
/// (lattice_support) is held as if it touched. Returns the section centroids (y, z).
template <class Space, class T>
std::vector<Eigen::Vector2d> apply_boundaries(model<Space, T>& m, const scene& s, bool lattice) {
  const double tol = 1e-6 * min_spacing(s);
  double y_min = 1e300, y_max = -1e300, z_min = 1e300;
  for (const auto& v : s.section) {
    y_min = std::min(y_min, v.x());
    y_max = std::max(y_max, v.x());
    z_min = std::min(z_min, v.y());
  }
  const auto& bc = s.boundaries;
  std::map<unsigned, std::vector<int>> by_mask;
  std::vector<Eigen::Vector2d> centroids;
  for (int b = 0; b < m.num_blocks(); ++b) {
    const auto bb = shape_bounds(m.shape(b));
    const auto c = m.centroid(b);
    constexpr int iy = Space::dim == 2 ? 0 : 1, iz = Space::dim == 2 ? 1 : 2;
    centroids.emplace_back(c(iy), c(iz));
    const unsigned rests = lattice ? detail::lattice_support(m.shape(b), c, z_min, y_max, tol) : 0;
    unsigned mask = 0;
    if (bb.lo(iz) <= z_min + tol || (rests & 1u)) mask |= detail::side_dofs(bc.bottom, dof_uz);
    if (bb.hi(iy) >= y_max - tol || (rests & 2u)) mask |= detail::side_dofs(bc.back, dof_uy);
    if (bb.lo(iy) <= y_min + tol) mask |= detail::side_dofs(bc.front, dof_uy);
    if constexpr (Space::dim == 3)
      if (bb.lo(0) <= tol || bb.hi(0) >= s.length_x - tol)
        mask |= detail::side_dofs(bc.sides, dof_ux);
    if (mask) by_mask[mask].push_back(b);
  }
  for (const auto& [mask, blocks] : by_mask)
    m.constrain_all(blocks, mask);
  return centroids;
}

/// Builds the scene's model in `Space`: blocks (generate_scene_blocks), density gamma / g,
/// lump points by `rule`, gravity (0, 0, -g), boundary conditions (apply_boundaries).
/// runs_plane_strain(s) says which space the scene asks for.
template <class Space, class T = double, class Rule = corner_rule>
scene_model<Space, T> build_scene_model(const scene& s, const Rule& rule = Rule{}) {
  auto gen = generate_scene_blocks<Space>(s);
  scene_model<Space, T> sm{
      s,
      fdem::model<Space, T>(gen.blocks.blocks, gen.materials, s.unit_weight / s.gravity, rule),
      {},
      gen.lattice};
  sm.model.set_gravity(Eigen::Vector3d(0, 0, -s.gravity));
  sm.section_centroid = apply_boundaries(sm.model, s, gen.lattice);
  return sm;
}

} // namespace fdem
