// ParaView output of a model: blocks as a VTK XML unstructured grid (.vtu: polygons in plane
// strain, polyhedra in 3D), the lump points and the block faces as poly data (.vtp), and one .pvd
// collection per kind with an entry per excavation stage (timestep = depth). Geometry is the
// initial one with a per-vertex displacement field (ParaView's Warp By Vector shows the deformed
// state). Field names carry their SI unit; docs/PARAVIEW.md lists them. No VTK library needed.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/io/atomic_file.hpp"
#include "fdem/io/vtk_xml.hpp"
#include "fdem/law/point_state.hpp"
#include "fdem/model/model.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace fdem::io {

/// How numeric arrays are stored: chosen by size, or forced.
enum class vtk_encoding { automatic, ascii, binary };
/// What becomes of removed (excavated) blocks in the block and face files.
enum class vtk_removed {
  omit, ///< left out (the default: ParaView shows what is still there)
  flag, ///< kept, with state = block_removed
};

/// Block states in the "state" cell array.
enum vtk_block_state : std::int32_t {
  block_free = 0,        ///< no degree of freedom fixed
  block_constrained = 1, ///< some fixed (rollers), others free
  block_fixed = 2,       ///< every degree of freedom fixed
  block_removed = 3,     ///< excavated (only written with vtk_removed::flag)
};

struct vtk_options {
  vtk_encoding encoding = vtk_encoding::automatic;
  /// automatic: appended raw binary for models with more blocks than this, ASCII otherwise.
  int binary_above_blocks = 2000;
  vtk_removed removed = vtk_removed::omit;
  bool faces = true; ///< vtk_writer also writes the faces file of each stage

  void validate() const {
    fdem::detail::require(binary_above_blocks >= 0, "vtk_options.binary_above_blocks",
                          binary_above_blocks, "must be >= 0");
  }
  /// Whether a model of `blocks` blocks is written in binary.
  bool binary_for(int blocks) const {
    return encoding == vtk_encoding::binary ||
           (encoding == vtk_encoding::automatic && blocks > binary_above_blocks);
  }
};

/// What a file says about the stage it shows (FieldData: TimeValue, stage_index, stage_label).
struct vtk_stage_info {
  double depth = NAN; ///< excavation depth [m]; NaN: not a stage (no TimeValue written)
  int index = -1;     ///< stage number, -1 for none
  std::string label;
  /// Per block (empty: not written): 1 moving in the stage's failure mechanism, 2 a loose block
  /// the stage took out (shown with vtk_removed::flag), 0 otherwise; the blocks' "mechanism".
  std::vector<std::int32_t> mechanism;
};

namespace detail {

inline Eigen::Vector3d to_world(const Eigen::Vector2d& v) { return {0.0, v.x(), v.y()}; }
inline Eigen::Vector3d to_world(const Eigen::Vector3d& v) { return v; }
/// A rotation (or angular velocity) as a world vector: plane strain turns about x.
template <int R> Eigen::Vector3d rotation_to_world(const Eigen::Matrix<double, R, 1>& r) {
  if constexpr (R == 1)
    return {r(0), 0.0, 0.0};
  else
    return r;
}

template <class T> void push3(std::vector<T>& a, const Eigen::Vector3d& v) {
  for (int d = 0; d < 3; ++d)
    a.push_back(static_cast<T>(v(d)));
}

/// The blocks a file shows, in index order.
template <class Space, class T>
std::vector<int> shown_blocks(const model<Space, T>& m, const vtk_options& opt) {
  std::vector<int> out;
  for (int b = 0; b < m.num_blocks(); ++b)
    if (opt.removed == vtk_removed::flag || m.is_active(b)) out.push_back(b);
  return out;
}

template <class Space, class T> std::int32_t block_state(const model<Space, T>& m, int b) {
  if (!m.is_active(b)) return block_removed;
  if (m.is_fixed(b)) return block_fixed;
  return m.fixed_dofs(b) ? block_constrained : block_free;
}

/// A file's head: the document (binary above opt's block count), its root element `kind`, the
/// stage's FieldData and the open Piece with `piece` attributes.
template <class Space, class T>
vtk_document begin_piece(const char* kind, const model<Space, T>& m, const vtk_options& opt,
                         const vtk_stage_info& stage, const std::string& piece) {
  vtk_document doc(kind, opt.binary_for(m.num_blocks()));
  doc.open(kind);
  doc.open("FieldData");
  if (std::isfinite(stage.depth)) doc.field_value("TimeValue", stage.depth);
  if (std::isfinite(stage.depth)) doc.field_value("excavation_depth_m", stage.depth);
  doc.field_value("stage_index", static_cast<std::int32_t>(stage.index));
  doc.string_array("stage_label", stage.label);
  doc.string_array("space", Space::name);
  doc.field_value("model_time_s", m.time());
  doc.field_value("model_steps", static_cast<std::int64_t>(m.steps()));
  doc.close();
  doc.open("Piece", piece);
  return doc;
}

/// A file's geometry: the Points, then the `cells` element with its connectivity and offsets,
/// left open for more arrays (finish() closes it).
inline void points_and_cells(vtk_document& doc, const std::vector<double>& xyz, const char* cells,
                             const std::vector<std::int64_t>& conn,
                             const std::vector<std::int64_t>& offsets) {
  doc.open("Points");
  doc.array("Points", 3, xyz);
  doc.close();
  doc.open(cells);
  doc.array("connectivity", 1, conn);
  doc.array("offsets", 1, offsets);
}

/// The vertices a blocks or faces file lists, each with its block's rigid motion there: the
/// Points, the connectivity (every vertex once, in order) and the point data displacement_m.
template <class T> struct block_vertex_list {
  std::vector<double> xyz;
  std::vector<T> displacement;
  std::vector<std::int64_t> conn;

  std::int64_t count() const { return static_cast<std::int64_t>(xyz.size() / 3); }
  /// Appends the vertex `p` (block frame) of block `b`.
  template <class Space, class P> void add(const model<Space, T>& m, int b, const P& p) {
    conn.push_back(count());
    push3(xyz, to_world(p));
    push3(displacement, to_world(m.point_displacement(b, p)));
  }
  /// The PointData element: displacement_m, the default vector.
  void write_point_data(vtk_document& doc) const {
    doc.open("PointData", " Vectors=\"displacement_m\"");
    doc.array("displacement_m", 3, displacement);
    doc.close();
  }
};

/// The distinct vertices of a 3D block (faces share corners; merged within 1e-9 of its size) and
/// each face's loop as indices into them.
struct block_vertices {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::vector<std::int64_t>> faces;
};
inline block_vertices distinct_vertices(const geometry::polyhedron& body) {
  block_vertices out;
  double size = 0;
  for (const auto& f : body.faces)
    for (const auto& v : f.loop)
      size = std::max(size, v.cwiseAbs().maxCoeff());
  const double tol = 1e-9 * std::max(size, 1.0);
  for (const auto& f : body.faces) {
    std::vector<std::int64_t> loop;
    for (const auto& v : f.loop) {
      std::size_t k = 0;
      while (k < out.points.size() && (out.points[k] - v).cwiseAbs().maxCoeff() > tol)
        ++k;
      if (k == out.points.size()) out.points.push_back(v);
      loop.push_back(static_cast<std::int64_t>(k));
    }
    out.faces.push_back(std::move(loop));
  }
  return out;
}

/// Normal force [N, N/m in plane strain; compression positive] of the linear normal spring at
/// lump point k of contact c from the current state: -kn S dun, zero where a broken point is
/// open (the contact laws' linear_normal and mohr_coulomb; a dashpot's share is not included).
template <class Space, class T> double point_normal_force(const model<Space, T>& m, int c, int k) {
  const double dun = m.normal_opening(c, k);
  if ((m.point_flags(c, k) & point_broken) && dun > 0) return 0.0;
  return -m.materials()[static_cast<std::size_t>(m.contact_material(c))].normal_stiffness *
         m.point_area(c, k) * dun;
}

/// Shear force of lump point k of contact c on block j, in world axes.
template <class Space, class T>
Eigen::Vector3d point_shear_force(const model<Space, T>& m, int c, int k) {
  const auto n = m.contact_normal(c);
  if constexpr (Space::dim == 2) {
    return m.point_shear_force(c, k) * Eigen::Vector3d(0.0, n.y(), -n.x());
  } else {
    const Eigen::Vector3d t1 = m.contact_tangent(c), t2 = n.cross(t1);
    return m.point_shear_force(c, k, 0) * t1 + m.point_shear_force(c, k, 1) * t2;
  }
}

} // namespace detail

/// The blocks as the text of a .vtu file: cells VTK_POLYGON (7, plane strain, in the x = 0
/// plane of world (x, y, z)) or VTK_POLYHEDRON (42, 3D); point data displacement_m (the rigid
/// motion of each vertex); cell data block_id, state, fixed_dofs, displacement_m,
/// stage_displacement_m, velocity_m_per_s, rotation_rad, angular_velocity_rad_per_s,
/// area_m2 (plane strain) or volume_m3 (3D) and joint_sets (bit s set when a face is of set s).
template <class Space, class T>
std::string blocks_vtu(const model<Space, T>& m, const vtk_options& opt = {},
                       const vtk_stage_info& stage = {}) {
  opt.validate();
  constexpr bool is3d = Space::dim == 3;
  const std::vector<int> blocks = detail::shown_blocks(m, opt);
  detail::block_vertex_list<T> vertices;
  std::vector<std::int64_t> offsets, faces, face_offsets;
  std::vector<std::uint8_t> types;
  for (int b : blocks) {
    if constexpr (is3d) {
      const auto bv = detail::distinct_vertices(m.shape(b).body);
      const auto first = vertices.count();
      for (const auto& p : bv.points)
        vertices.add(m, b, p);
      faces.push_back(static_cast<std::int64_t>(bv.faces.size()));
      for (const auto& f : bv.faces) {
        faces.push_back(static_cast<std::int64_t>(f.size()));
        for (auto k : f)
          faces.push_back(first + k);
      }
      face_offsets.push_back(static_cast<std::int64_t>(faces.size()));
      types.push_back(42);
    } else {
      for (const auto& p : m.shape(b).outline)
        vertices.add(m, b, p);
      types.push_back(7);
    }
    offsets.push_back(static_cast<std::int64_t>(vertices.conn.size()));
  }

  std::vector<std::int32_t> id, state, dofs, sets, mechanism;
  std::vector<T> u, su, v, th, w;
  std::vector<double> measure;
  const bool marks = stage.mechanism.size() == static_cast<std::size_t>(m.num_blocks());
  for (int b : blocks) {
    id.push_back(b);
    if (marks) mechanism.push_back(stage.mechanism[static_cast<std::size_t>(b)]);
    state.push_back(detail::block_state(m, b));
    dofs.push_back(static_cast<std::int32_t>(m.fixed_dofs(b)));
    detail::push3(u, detail::to_world(m.displacement(b)));
    detail::push3(su, detail::to_world(m.stage_displacement(b)));
    detail::push3(v, detail::to_world(m.velocity(b)));
    detail::push3(th, detail::rotation_to_world<Space::rot>(m.rotation(b)));
    detail::push3(w, detail::rotation_to_world<Space::rot>(m.angular_velocity(b)));
    measure.push_back(m.measure(b));
    std::int32_t mask = 0;
    auto mark = [&mask](int tag) {
      if (tag >= 0 && tag < 31) mask |= std::int32_t{1} << tag;
    };
    if constexpr (is3d)
      for (const auto& f : m.shape(b).body.faces)
        mark(f.tag);
    else
      for (int t : m.shape(b).edge_tag)
        mark(t);
    sets.push_back(mask);
  }

  auto doc = detail::begin_piece("UnstructuredGrid", m, opt, stage,
                                 " NumberOfPoints=\"" + std::to_string(vertices.count()) +
                                     "\" NumberOfCells=\"" + std::to_string(blocks.size()) + "\"");
  vertices.write_point_data(doc);
  doc.open("CellData", " Scalars=\"block_id\" Vectors=\"displacement_m\"");
  doc.array("block_id", 1, id);
  doc.array("state", 1, state);
  doc.array("fixed_dofs", 1, dofs);
  doc.array("displacement_m", 3, u);
  doc.array("stage_displacement_m", 3, su);
  doc.array("velocity_m_per_s", 3, v);
  doc.array("rotation_rad", 3, th);
  doc.array("angular_velocity_rad_per_s", 3, w);
  doc.array(is3d ? "volume_m3" : "area_m2", 1, measure);
  doc.array("joint_sets", 1, sets);
  if (marks) doc.array("mechanism", 1, mechanism);
  doc.close();
  detail::points_and_cells(doc, vertices.xyz, "Cells", vertices.conn, offsets);
  doc.array("types", 1, types);
  if constexpr (is3d) {
    doc.array("faces", 1, faces);
    doc.array("faceoffsets", 1, face_offsets);
  }
  return doc.finish();
}

/// The lump points of the active contacts as the text of a .vtp file (one vertex each, at its
/// initial position): point data contact_id, point_index, block_i, block_j, material,
/// normal_force_N (compression positive), shear_force_N (on block j, world axes),
/// normal_stress_Pa, shear_stress_Pa, area_m2, opening_m, normal, slipping, broken,
/// pore_pressure_Pa (only when the model has pore pressures: a scene with water) and
/// displacement_m (mean of the two blocks' motion there). Plane strain forces are per metre
/// along x and areas are lengths times 1 m.
template <class Space, class T>
std::string points_vtp(const model<Space, T>& m, const vtk_options& opt = {},
                       const vtk_stage_info& stage = {}) {
  opt.validate();
  std::vector<double> xyz;
  std::vector<std::int32_t> contact, index, bi, bj, material;
  std::vector<T> fn, fs, sn, ss, area, opening, normal, disp;
  std::vector<std::uint8_t> slipping, broken;
  std::vector<T> pore; // written only when the model has pore pressures (a scene with water)
  std::vector<std::int64_t> conn, offsets;
  for (int c : m.active_contacts()) {
    const Eigen::Vector3d n = detail::to_world(m.contact_normal(c));
    for (int k = 0; k < Space::points; ++k) {
      const auto p = m.point_position(c, k);
      conn.push_back(static_cast<std::int64_t>(xyz.size() / 3));
      offsets.push_back(static_cast<std::int64_t>(conn.size()));
      detail::push3(xyz, detail::to_world(p));
      contact.push_back(c);
      index.push_back(k);
      bi.push_back(m.contact_block_i(c));
      bj.push_back(m.contact_block_j(c));
      material.push_back(m.contact_material(c));
      const double s = m.point_area(c, k), f = detail::point_normal_force(m, c, k);
      const Eigen::Vector3d shear = detail::point_shear_force(m, c, k);
      fn.push_back(static_cast<T>(f));
      detail::push3(fs, shear);
      sn.push_back(static_cast<T>(s > 0 ? f / s : 0.0));
      ss.push_back(static_cast<T>(s > 0 ? shear.norm() / s : 0.0));
      area.push_back(static_cast<T>(s));
      opening.push_back(static_cast<T>(m.normal_opening(c, k)));
      detail::push3(normal, n);
      const auto ui = m.point_displacement(m.contact_block_i(c), p);
      const auto uj = m.point_displacement(m.contact_block_j(c), p);
      const typename model<Space, T>::vec mean = 0.5 * (ui + uj);
      detail::push3(disp, detail::to_world(mean));
      const std::uint8_t flags = m.point_flags(c, k);
      slipping.push_back((flags & point_slipping) ? 1 : 0);
      if (m.has_pore_pressures()) pore.push_back(static_cast<T>(m.point_pore_pressure(c, k)));
      broken.push_back((flags & point_broken) ? 1 : 0);
    }
  }
  auto doc = detail::begin_piece("PolyData", m, opt, stage,
                                 " NumberOfPoints=\"" + std::to_string(conn.size()) +
                                     "\" NumberOfVerts=\"" + std::to_string(conn.size()) +
                                     "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                                     "NumberOfPolys=\"0\"");
  doc.open("PointData", " Scalars=\"normal_stress_Pa\" Vectors=\"shear_force_N\"");
  doc.array("contact_id", 1, contact);
  doc.array("point_index", 1, index);
  doc.array("block_i", 1, bi);
  doc.array("block_j", 1, bj);
  doc.array("material", 1, material);
  doc.array("normal_force_N", 1, fn);
  doc.array("shear_force_N", 3, fs);
  doc.array("normal_stress_Pa", 1, sn);
  doc.array("shear_stress_Pa", 1, ss);
  doc.array("area_m2", 1, area);
  doc.array("opening_m", 1, opening);
  doc.array("normal", 3, normal);
  doc.array("slipping", 1, slipping);
  doc.array("broken", 1, broken);
  if (m.has_pore_pressures()) doc.array("pore_pressure_Pa", 1, pore);
  doc.array("displacement_m", 3, disp);
  doc.close();
  detail::points_and_cells(doc, xyz, "Verts", conn, offsets);
  return doc.finish();
}

/// The blocks' faces (3D: polygons) or edges (plane strain: lines) as the text of a .vtp file,
/// each cell one face of one block: cell data block_id and joint_set (the set that made the
/// face, -1 for a domain boundary or cut), point data displacement_m. Colour by joint_set to see
/// the joint pattern.
template <class Space, class T>
std::string faces_vtp(const model<Space, T>& m, const vtk_options& opt = {},
                      const vtk_stage_info& stage = {}) {
  opt.validate();
  constexpr bool is3d = Space::dim == 3;
  detail::block_vertex_list<T> vertices;
  std::vector<std::int64_t> offsets;
  std::vector<std::int32_t> id, set;
  for (int b : detail::shown_blocks(m, opt)) {
    if constexpr (is3d) {
      for (const auto& f : m.shape(b).body.faces) {
        for (const auto& p : f.loop)
          vertices.add(m, b, p);
        offsets.push_back(static_cast<std::int64_t>(vertices.conn.size()));
        id.push_back(b);
        set.push_back(f.tag);
      }
    } else {
      const auto& s = m.shape(b);
      for (std::size_t e = 0; e < s.outline.size(); ++e) {
        vertices.add(m, b, s.outline[e]);
        vertices.add(m, b, s.outline[(e + 1) % s.outline.size()]);
        offsets.push_back(static_cast<std::int64_t>(vertices.conn.size()));
        id.push_back(b);
        set.push_back(s.edge_tag[e]);
      }
    }
  }
  const std::string cells = std::to_string(id.size());
  auto doc = detail::begin_piece(
      "PolyData", m, opt, stage,
      " NumberOfPoints=\"" + std::to_string(vertices.count()) +
          "\" NumberOfVerts=\"0\" NumberOfLines=\"" + (is3d ? "0" : cells) +
          "\" NumberOfStrips=\"0\" NumberOfPolys=\"" + (is3d ? cells : "0") + "\"");
  vertices.write_point_data(doc);
  doc.open("CellData", " Scalars=\"joint_set\"");
  doc.array("block_id", 1, id);
  doc.array("joint_set", 1, set);
  doc.close();
  detail::points_and_cells(doc, vertices.xyz, is3d ? "Polys" : "Lines", vertices.conn, offsets);
  return doc.finish();
}

/// The reinforcement as the text of a .vtp file of lines, one cell per link over the stretch of
/// its element it stands for (a tendon: head to the start of the bond; a crossing: halfway to
/// its neighbours, or to the bond's start and the element's tip): cell data element_id,
/// link_id, kind (0 crossing, 1 tendon), axial_force_N (one element, tension > 0),
/// shear_force_N, state (0 elastic, 1 yielding, 2 slack, 3 ruptured, 4 a block removed); point
/// data displacement_m (of the head-side block). Colour by axial_force_N.
template <class Space, class T>
std::string reinforcement_vtp(const model<Space, T>& m, const vtk_options& opt = {},
                              const vtk_stage_info& stage = {}) {
  opt.validate();
  std::vector<double> xyz;
  std::vector<T> disp;
  std::vector<std::int64_t> conn, offsets;
  std::vector<std::int32_t> element, link, kind, state;
  std::vector<double> axial, shear;
  for (int l = 0; l < m.num_links(); ++l) {
    const int e = m.link_element(l);
    const auto& el = m.reinforcement(e);
    const auto a = el.direction.normalized().eval();
    const bool tendon = m.link_type(l) == link_kind::tendon;
    double t0 = 0, t1 = el.free_length();
    if (!tendon) {
      const double t = m.link_distance(l);
      const bool first =
          l == 0 || m.link_element(l - 1) != e || m.link_type(l - 1) == link_kind::tendon;
      const bool last = l + 1 == m.num_links() || m.link_element(l + 1) != e;
      t0 = first ? el.free_length() : 0.5 * (m.link_distance(l - 1) + t);
      t1 = last ? el.length : 0.5 * (t + m.link_distance(l + 1));
    }
    for (const double t : {t0, t1}) {
      const auto p = (el.head + t * a).eval();
      conn.push_back(static_cast<std::int64_t>(xyz.size() / 3));
      detail::push3(xyz, detail::to_world(p));
      detail::push3(disp, detail::to_world(m.point_displacement(m.link_block_i(l), p)));
    }
    offsets.push_back(static_cast<std::int64_t>(conn.size()));
    element.push_back(e);
    link.push_back(l);
    kind.push_back(tendon ? 1 : 0);
    axial.push_back(m.link_axial_force(l));
    shear.push_back(m.link_shear_force(l));
    const auto f = m.link_flags(l);
    state.push_back(!m.is_active(m.link_block_i(l)) || !m.is_active(m.link_block_j(l)) ? 4
                    : (f & link_ruptured)                                              ? 3
                    : (f & link_yielding)                                              ? 1
                    : (f & link_slack)                                                 ? 2
                                                                                       : 0);
  }
  auto doc = detail::begin_piece("PolyData", m, opt, stage,
                                 " NumberOfPoints=\"" + std::to_string(xyz.size() / 3) +
                                     "\" NumberOfVerts=\"0\" NumberOfLines=\"" +
                                     std::to_string(link.size()) +
                                     "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\"");
  doc.open("PointData", " Vectors=\"displacement_m\"");
  doc.array("displacement_m", 3, disp);
  doc.close();
  doc.open("CellData", " Scalars=\"axial_force_N\"");
  doc.array("element_id", 1, element);
  doc.array("link_id", 1, link);
  doc.array("kind", 1, kind);
  doc.array("axial_force_N", 1, axial);
  doc.array("shear_force_N", 1, shear);
  doc.array("state", 1, state);
  doc.close();
  detail::points_and_cells(doc, xyz, "Lines", conn, offsets);
  return doc.finish();
}

/// Writes blocks_vtu(m) to `path` atomically.
template <class Space, class T>
void write_blocks_vtu(const model<Space, T>& m, const std::string& path,
                      const vtk_options& opt = {}, const vtk_stage_info& stage = {}) {
  write_file_atomic(path, blocks_vtu(m, opt, stage));
}
/// Writes points_vtp(m) to `path` atomically.
template <class Space, class T>
void write_points_vtp(const model<Space, T>& m, const std::string& path,
                      const vtk_options& opt = {}, const vtk_stage_info& stage = {}) {
  write_file_atomic(path, points_vtp(m, opt, stage));
}
/// Writes faces_vtp(m) to `path` atomically.
template <class Space, class T>
void write_faces_vtp(const model<Space, T>& m, const std::string& path, const vtk_options& opt = {},
                     const vtk_stage_info& stage = {}) {
  write_file_atomic(path, faces_vtp(m, opt, stage));
}

/// A .pvd collection: one DataSet per (timestep, file), sorted by timestep.
struct pvd_entry {
  double timestep;
  std::string file; ///< relative to the collection's directory
  std::string note; ///< written as an XML comment beside the entry
};
inline std::string pvd_text(const std::vector<pvd_entry>& entries) {
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
                  "byte_order=\"";
  s += detail::host_is_little_endian() ? "LittleEndian" : "BigEndian";
  s += "\">\n  <Collection>\n";
  for (const auto& e : entries) {
    std::string note;
    for (char ch : e.note) // a comment may not hold "--"
      if (ch >= ' ' && !(ch == '-' && !note.empty() && note.back() == '-')) note += ch;
    if (!note.empty()) s += "    <!-- " + note + " -->\n";
    s += "    <DataSet timestep=\"";
    detail::append_number(s, e.timestep);
    s += "\" group=\"\" part=\"0\" file=\"" + detail::xml_escape(e.file) + "\"/>\n";
  }
  s += "  </Collection>\n</VTKFile>\n";
  return s;
}

/// A phreatic surface as the text of a .vtp file: the polyline z_w(y) at x = 0 over [y0, y1]
/// (plane strain), or that polyline extruded over x in [0, length_x] as a strip of quads (3D), in
/// model axes; point data water_level_m (z_w). `table.at(x, y)` is sampled at its breaks and at
/// `samples` points between y0 and y1.
template <class Table>
std::string water_surface_vtp(const Table& table, double y0, double y1, double length_x,
                              bool three_d, int samples = 64) {
  std::vector<double> ys{y0, y1};
  for (int k = 1; k < samples; ++k)
    ys.push_back(y0 + (y1 - y0) * k / samples);
  for (const auto& p : table.points())
    if (p.x() > y0 && p.x() < y1) ys.push_back(p.x());
  std::sort(ys.begin(), ys.end());
  ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
  std::vector<double> xyz, level;
  std::vector<std::int64_t> conn, offsets;
  const int rows = three_d ? 2 : 1;
  for (int r = 0; r < rows; ++r)
    for (double y : ys) {
      const double x = r == 0 ? 0.0 : length_x, z = table.at(x, y);
      xyz.insert(xyz.end(), {x, y, z});
      level.push_back(z);
    }
  const auto n = static_cast<std::int64_t>(ys.size());
  if (three_d) {
    for (std::int64_t i = 0; i + 1 < n; ++i) {
      conn.insert(conn.end(), {i, i + 1, n + i + 1, n + i});
      offsets.push_back(static_cast<std::int64_t>(conn.size()));
    }
  } else {
    for (std::int64_t i = 0; i < n; ++i)
      conn.push_back(i);
    offsets.push_back(n);
  }
  detail::vtk_document doc("PolyData", false);
  doc.open("PolyData");
  doc.open("Piece", " NumberOfPoints=\"" + std::to_string(xyz.size() / 3) +
                        "\" NumberOfVerts=\"0\"" + " NumberOfLines=\"" +
                        std::string(three_d ? "0" : "1") +
                        "\" NumberOfStrips=\"0\" NumberOfPolys=\"" +
                        std::to_string(three_d ? n - 1 : 0) + "\"");
  doc.open("PointData", " Scalars=\"water_level_m\"");
  doc.array("water_level_m", 1, level);
  doc.close();
  detail::points_and_cells(doc, xyz, three_d ? "Polys" : "Lines", conn, offsets);
  return doc.finish();
}

/// The files one stage wrote (empty faces path when vtk_options::faces is off).
struct vtk_stage_files {
  std::string blocks, points, faces;
};

/// Writes a run's stages for ParaView: per stage `<basename>_blocks_NNNN.vtu`,
/// `<basename>_points_NNNN.vtp` and `<basename>_faces_NNNN.vtp` in `dir`, then rewrites the
/// collections `<basename>_blocks.pvd`, `_points.pvd`, `_faces.pvd` (timestep = depth [m]).
/// Every file is written atomically and a stage's datasets before the collections, so a run
/// killed at any point leaves valid collections of complete files. A stage at a depth already
/// in the collections replaces that entry (a critical-depth search revisits depths; its files
/// stay on disk), so the collections show the last state reached at each depth.
class vtk_writer {
public:
  vtk_writer(std::string dir, std::string basename, vtk_options opt = {})
      : dir_(std::move(dir)), base_(std::move(basename)), opt_(opt) {
    opt_.validate();
    fdem::detail::require(!base_.empty() && base_.find('/') == std::string::npos, "vtk basename",
                          base_, "must be a non-empty file name without '/'");
    fdem::detail::require(!dir_.empty(), "vtk directory", dir_, "must not be empty");
    make_directories(dir_);
  }

  /// Writes the model's current state as stage number stages() at excavation `depth` [m];
  /// `mechanism`: per block, as vtk_stage_info::mechanism (empty: no such array).
  template <class Space, class T>
  vtk_stage_files write_stage(const model<Space, T>& m, double depth, const std::string& label = {},
                              std::vector<std::int32_t> mechanism = {}) {
    fdem::detail::require_finite("vtk stage depth [m]", depth);
    const vtk_stage_info info{depth, stages_, label, std::move(mechanism)};
    char number[16];
    std::snprintf(number, sizeof number, "%04d", stages_);
    const std::string stem = base_ + "_", tail = std::string("_") + number;
    vtk_stage_files files{stem + "blocks" + tail + ".vtu", stem + "points" + tail + ".vtp",
                          opt_.faces ? stem + "faces" + tail + ".vtp" : std::string()};
    write_blocks_vtu(m, path(files.blocks), opt_, info);
    write_points_vtp(m, path(files.points), opt_, info);
    if (opt_.faces) write_faces_vtp(m, path(files.faces), opt_, info);
    // The reinforcement, once the model has links: its own collection.
    const std::string bolts = stem + "reinforcement" + tail + ".vtp";
    if (m.num_links() > 0) write_file_atomic(path(bolts), reinforcement_vtp(m, opt_, info));
    const std::string note =
        "stage " + std::to_string(stages_) + (label.empty() ? "" : ": ") + label;
    add_entry(blocks_, {depth, files.blocks, note}, "blocks");
    add_entry(points_, {depth, files.points, note}, "points");
    if (opt_.faces) add_entry(faces_, {depth, files.faces, note}, "faces");
    if (m.num_links() > 0) add_entry(reinforcement_, {depth, bolts, note}, "reinforcement");
    ++stages_;
    for (auto* f : {&files.blocks, &files.points, &files.faces})
      if (!f->empty()) *f = path(*f);
    return files;
  }

  int stages() const { return stages_; } ///< stages written so far
  /// The collection of `kind` ("blocks", "points" or "faces").
  std::string pvd_path(const std::string& kind) const { return path(base_ + "_" + kind + ".pvd"); }

private:
  std::string path(const std::string& file) const { return dir_ + "/" + file; }
  void add_entry(std::vector<pvd_entry>& list, pvd_entry e, const std::string& kind) {
    auto at = std::find_if(list.begin(), list.end(),
                           [&](const pvd_entry& x) { return x.timestep >= e.timestep; });
    if (at != list.end() && at->timestep == e.timestep)
      *at = std::move(e);
    else
      list.insert(at, std::move(e));
    write_file_atomic(pvd_path(kind), pvd_text(list));
  }

  std::string dir_, base_;
  vtk_options opt_;
  int stages_ = 0;
  std::vector<pvd_entry> blocks_, points_, faces_, reinforcement_;
};

} // namespace fdem::io
