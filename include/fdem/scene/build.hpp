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

#include <algorithm>
#include <map>
#include <sstream>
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

namespace detail {

/// The blocks of the scene's cutter in `Space` (the lattice generators or the general cutter).
template <class Space>
rock_mass<Space> cut_scene(const scene& s, const std::vector<joint_set>& sets, bool lattice,
                           double min_fraction) {
  const prism_domain domain{s.section, s.length_x};
  if (lattice) {
    generation_options opt;
    opt.clip = s.clip;
    opt.min_fraction = min_fraction;
    if constexpr (Space::dim == 2)
      return generate_plane_strain(sets, domain, opt);
    else
      return generate_3d(sets, domain, opt);
  }
  cut_sets cs;
  cs.sets = sets;
  for (const auto& j : s.sets)
    cs.persistence.push_back(j.persistence);
  cs.intact_tag = static_cast<int>(sets.size());
  cut_options opt;
  opt.clip = s.clip;
  opt.min_fraction = min_fraction;
  opt.anchor = scene_reference(s);
  if constexpr (Space::dim == 2)
    return cut_plane_strain(cs, domain, opt);
  else
    return cut_3d(cs, domain, opt);
}

/// Refuses a scene whose cutter kept no block, saying why. The lattice generators drop a clipped
/// piece below min_fraction of a lattice cell, so a section smaller than that fraction of a cell
/// keeps nothing; unclipped, a cell is kept when its centroid lies in the section, and a section
/// thinner than a cell may hold none.
template <class Space>
[[noreturn]] void refuse_empty_scene(const scene& s, const std::vector<joint_set>& sets,
                                     bool lattice) {
  if (!s.clip)
    require_field(false, "scene.clip", "false",
                  "keeps whole cells whose centroid lies in the section, and no cell's does (the "
                  "section is thinner than a cell): use clip = true or smaller spacings");
  double largest = 0;
  for (const auto& b : cut_scene<Space>(s, sets, lattice, 0.0).blocks)
    largest = std::max(largest, properties(b).measure);
  if (lattice && s.min_fraction > 0 && largest > 0) {
    double cell = 1; // the cell of the sets that cut the section: spacings / |det(normals)|
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    int r = 0;
    for (const auto& j : sets)
      if (Space::dim == 3 || !normal_to_x(j)) {
        cell *= j.spacing;
        m.row(r++) = j.normal().transpose();
      }
    if (Space::dim == 2) m.row(2) = Eigen::RowVector3d::UnitX(); // the in-plane pair's det
    cell /= std::abs(m.determinant());
    std::ostringstream why;
    why.precision(3);
    why << "drops every block: each clipped piece is below that fraction of a lattice cell ("
        << cell << (Space::dim == 3 ? " m^3" : " m^2") << "), the largest being " << largest / cell
        << " of it (the section is small against the joint spacings); "
        << "allowed: min_fraction below " << largest / cell << ", or smaller spacings";
    require_field(false, "scene.min_fraction", s.min_fraction, why.str().c_str());
  }
  throw invalid_parameter(describe("scene block count", 0, "the scene produced no blocks"));
}

} // namespace detail

/// Cuts the scene into blocks in `Space`. A plane-strain cut of a scene that is not uniform
/// along x is refused. A block count over the memory budget is refused before allocating. A
/// scene that keeps no block is refused, naming why (detail::refuse_empty_scene).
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
  for (const auto& j : sets)
    out.materials.push_back(j.material);
  out.lattice = lattice_scene(s, ps);
  if (!out.lattice) out.materials.push_back(s.intact_rock);
  out.blocks = detail::cut_scene<Space>(s, sets, out.lattice, s.min_fraction);
  if (out.blocks.blocks.empty()) detail::refuse_empty_scene<Space>(s, sets, out.lattice);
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
  if (e.lattice) {
    // The lattice generators' own estimate (the one their budget check uses).
    double cell = 1;
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    for (std::size_t r = 0; r < cutting.size(); ++r) {
      cell *= sets[cutting[r]].spacing;
      m.row(static_cast<int>(r)) = sets[cutting[r]].normal().transpose();
    }
    if (e.plane_strain) m.row(2) = Eigen::RowVector3d::UnitX(); // the in-plane pair's det
    e.blocks = e.plane_strain
                   ? domain.area() * std::abs(m.determinant()) / cell * 1.1 + 4
                   : domain.area() * s.length_x * std::abs(m.determinant()) / cell * 1.1 + 8;
  } else {
    const std::size_t pieces = s.clip ? convex_pieces(s.section, 0).size() : 1;
    e.blocks = detail::estimated_pieces(sets, cutting, domain, !e.plane_strain, pieces);
  }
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

/// Points inside each face of a convex shape (the mean of its vertices).
inline std::vector<Eigen::Vector2d> face_points(const block_shape<plane_strain>& s) {
  std::vector<Eigen::Vector2d> out;
  for (std::size_t i = 0, n = s.outline.size(); i < n; ++i)
    out.push_back(0.5 * (s.outline[i] + s.outline[(i + 1) % n]));
  return out;
}
inline std::vector<Eigen::Vector3d> face_points(const block_shape<space_3d>& s) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& f : s.body.faces) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& v : f.loop)
      c += v;
    out.push_back(c / static_cast<double>(f.loop.size()));
  }
  return out;
}
/// The largest signed distance of `p` beyond a face plane of a convex shape (0: on its surface).
inline double beyond(const block_shape<plane_strain>& s, const Eigen::Vector2d& p) {
  double worst = -1e300;
  for (std::size_t i = 0, n = s.outline.size(); i < n; ++i) {
    const Eigen::Vector2d e = s.outline[(i + 1) % n] - s.outline[i];
    worst = std::max(worst, Eigen::Vector2d(e.y(), -e.x()).normalized().dot(p - s.outline[i]));
  }
  return worst;
}
inline double beyond(const block_shape<space_3d>& s, const Eigen::Vector3d& p) {
  double worst = -1e300;
  for (const auto& f : s.body.faces)
    worst = std::max(worst, f.normal.dot(p) - f.offset);
  return worst;
}

/// Sides each block of the general cutter rests on through a piece the cutter dropped (below
/// min_fraction): a block sharing a face with a dropped piece that touches the bottom (bit 1)
/// or the back (bit 2), itself or through other dropped pieces, rests on that side, as it would on
/// the piece had it been kept and held. Without it, a block above a dropped sliver of the bottom
/// row hangs with nothing under it (the general cutter's case of the lattice's jagged bottom row,
/// lattice_support).
template <class Space>
std::vector<unsigned> dropped_support(const rock_mass<Space>& rm, double z_min, double y_max,
                                      double tol) {
  constexpr int iy = Space::dim == 2 ? 0 : 1, iz = Space::dim == 2 ? 1 : 2;
  std::vector<unsigned> rests(rm.blocks.size(), 0u);
  if (rm.dropped.empty()) return rests;
  auto touches = [tol](const auto& shape, const auto& box, const auto& p) {
    return ((p - box.lo).array() >= -tol).all() && ((box.hi - p).array() >= -tol).all() &&
           std::abs(beyond(shape, p)) <= tol;
  };
  // Sides each dropped piece leans on: touching them, or through dropped pieces that do (two
  // joints crossing inside a dropped band leave a piece above the band's bottom).
  const std::size_t nd = rm.dropped.size();
  std::vector<bounds<Space>> dbox;
  std::vector<unsigned> sides(nd, 0u);
  for (std::size_t d = 0; d < nd; ++d) {
    dbox.push_back(shape_bounds(rm.dropped[d]));
    sides[d] =
        (dbox[d].lo(iz) <= z_min + tol ? 1u : 0u) | (dbox[d].hi(iy) >= y_max - tol ? 2u : 0u);
  }
  for (bool grew = true; grew;) {
    grew = false;
    for (std::size_t d = 0; d < nd; ++d)
      for (const auto& p : face_points(rm.dropped[d]))
        for (std::size_t e = 0; e < nd; ++e)
          if ((sides[e] & ~sides[d]) && touches(rm.dropped[e], dbox[e], p)) {
            sides[d] |= sides[e];
            grew = true;
          }
  }
  std::vector<bounds<Space>> box;
  for (const auto& b : rm.blocks)
    box.push_back(shape_bounds(b));
  for (std::size_t d = 0; d < nd; ++d) {
    if (!sides[d]) continue;
    for (const auto& p : face_points(rm.dropped[d]))
      for (std::size_t b = 0; b < rm.blocks.size(); ++b)
        if (touches(rm.blocks[b], box[b], p)) rests[b] |= sides[d];
  }
  return rests;
}

/// The DOFs a side of `kind` holds: all (fixed), the one normal to it (roller) or none.
inline unsigned side_dofs(boundary_kind kind, unsigned normal) {
  return kind == boundary_kind::fixed ? dof_all : kind == boundary_kind::roller ? normal : 0u;
}

} // namespace detail

/// Applies the scene's boundary conditions by side of the section's bounding box: a block
/// touching a side (its bounds within 1e-6 of the smallest spacing of it) gets that side's DOFs
/// (boundary_spec), and a block resting on the bottom or the back without touching it is held
/// as if it touched: on the lattice path a whole cell whose neighbour cell lies beyond that
/// side (lattice_support), on the general cutter's a block on a dropped piece touching that side
/// (`rests`, from dropped_support: bit 1 bottom, bit 2 back). Returns the section centroids.
template <class Space, class T>
std::vector<Eigen::Vector2d> apply_boundaries(model<Space, T>& m, const scene& s, bool lattice,
                                              const std::vector<unsigned>& rests_on = {}) {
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
    const unsigned rests = lattice ? detail::lattice_support(m.shape(b), c, z_min, y_max, tol)
                           : static_cast<std::size_t>(b) < rests_on.size()
                               ? rests_on[static_cast<std::size_t>(b)]
                               : 0u;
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
  std::vector<unsigned> rests;
  if (!gen.lattice) {
    double y_max = -1e300, z_min = 1e300;
    for (const auto& v : s.section) {
      y_max = std::max(y_max, v.x());
      z_min = std::min(z_min, v.y());
    }
    rests = detail::dropped_support(gen.blocks, z_min, y_max, 1e-6 * min_spacing(s));
  }
  sm.section_centroid = apply_boundaries(sm.model, s, gen.lattice, rests);
  return sm;
}

} // namespace fdem
