// Joint water pressure: hydrostatic p = gamma_w max(0, z_w - z) under a phreatic surface (one per
// stage if asked), at every lump point of the active contacts as equal and opposite forces p A n
// on both blocks, and on the block faces against free water (a water-filled tension crack, faces
// exposed below the water by excavation, a submerged toe). The normal springs then carry the
// effective force, so the Coulomb strength and the tension cut-off act on effective stress
// (docs/MODEL_CHOICES.md).
#pragma once

#include "fdem/contact/detect.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/effects/block_loads.hpp"
#include "fdem/effects/face_pressure.hpp"
#include "fdem/effects/water_table.hpp"

#include <Eigen/Core>

#include <cmath>
#include <functional>
#include <set>
#include <string>
#include <vector>

namespace fdem {

/// Water in the joints and against the free faces of the blocks.
struct joint_water {
  static constexpr const char* name = "joint_water";
  /// tables[s] is the phreatic surface of stage s, the last one that of every later stage (one
  /// table: the same water in every stage); empty: dry.
  std::vector<water_table> tables;
  double unit_weight = 9810.0; ///< gamma_w [N/m^3]
  int from_stage = 0;          ///< first stage with water (earlier stages are dry)
  /// Load the faces against free water (not only the joints). Off: only the lump points.
  bool free_faces = true;
  /// Faces against rock outside the model (a domain boundary: the base, the back, the sides of a
  /// 3D slab), which free water does not reach: `closed_face(face centroid, outward normal)` in
  /// (x, y, z) (plane strain: x = 0). Empty: every face not in contact is free.
  std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&)> closed_face;

  /// The same water table in every stage.
  static joint_water with(water_table w, double gamma_w = 9810.0) {
    joint_water j;
    j.tables.push_back(std::move(w));
    j.unit_weight = gamma_w;
    return j;
  }

  /// Throws invalid_parameter naming the field for gamma_w <= 0 or NaN, or a negative stage.
  void validate() const {
    detail::require_positive("joint_water.unit_weight [N/m^3]", unit_weight);
    detail::require(from_stage >= 0, "joint_water.from_stage", from_stage, "must be >= 0");
  }

  /// Whether there is water at `stage`.
  bool acts_at(int stage) const { return stage >= from_stage && !tables.empty(); }
  /// The surface of `stage` (the last table for stages past the list).
  const water_table& table_at(int stage) const {
    detail::require(!tables.empty(), "joint_water.tables", "empty", "hold no water table");
    const std::size_t s = static_cast<std::size_t>(stage < 0 ? 0 : stage);
    return tables[s < tables.size() ? s : tables.size() - 1];
  }

  /// The hydrostatic pressure [Pa] at world point p ((y, z) or (x, y, z)) under surface w.
  template <int D>
  double pressure(const water_table& w, const Eigen::Matrix<double, D, 1>& p) const {
    const double x = D == 3 ? p(0) : 0.0, y = p(D - 2), z = p(D - 1);
    const double h = w.at(x, y) - z;
    return h > 0 ? unit_weight * h : 0.0;
  }

  /// Adds the water's forces of `stage` on the active blocks of `m` and the pore pressure at
  /// every lump point of its active contacts to `out`, with one note (the blocks it loads).
  template <class Model>
  void add_loads(const Model& m, int stage, block_loads<typename Model::space>& out,
                 effects_report& report) const {
    validate();
    if (!acts_at(stage)) return;
    using Space = typename Model::space;
    constexpr int D = Space::dim, P = Space::points;
    using vec = Eigen::Matrix<double, D, 1>;
    detail::vertical_gravity(m.gravity(), name);
    const water_table& w = table_at(stage);
    std::set<int> loaded;
    load_note note;
    note.effect = name;
    note.what = "water table of stage " + std::to_string(stage);
    // Joints: p A at each lump point, on j along n and on i against it.
    for (int c : m.active_contacts()) {
      const vec n = m.contact_normal(c);
      const int bi = m.contact_block_i(c), bj = m.contact_block_j(c);
      for (int k = 0; k < P; ++k) {
        const vec x = m.point_position(c, k);
        const double p = pressure<D>(w, x);
        if (!(p > 0)) continue;
        out.add_pore_pressure(c, k, p);
        const double f = p * m.point_area(c, k);
        out.add_force_at(bj, f * n, x);
        out.add_force_at(bi, -f * n, x);
        note.requested += f;
        loaded.insert(bi);
        loaded.insert(bj);
      }
    }
    if (free_faces) add_free_faces(m, w, out, note, loaded);
    note.placed = note.requested;
    note.blocks = static_cast<int>(loaded.size());
    report.notes.push_back(note);
  }

private:
  static Eigen::Vector3d as3(const Eigen::Vector2d& v) { return {0.0, v(0), v(1)}; }
  static Eigen::Vector3d as3(const Eigen::Vector3d& v) { return v; }

  /// Free faces: each active block's whole boundary, less the patches it shares with active
  /// blocks (there the lump points carry the water). Pressure pushes into the face.
  template <class Model>
  void add_free_faces(const Model& m, const water_table& w, block_loads<typename Model::space>& out,
                      load_note& note, std::set<int>& loaded) const {
    using Space = typename Model::space;
    constexpr int D = Space::dim;
    using vec = Eigen::Matrix<double, D, 1>;
    auto push = [&](int b, const vec& n_out, const pressure_resultant<D>& r, double sign) {
      if (!(r.magnitude > 0)) return;
      out.add_force_at(b, -sign * r.magnitude * n_out, r.point);
      if (sign > 0) {
        note.requested += r.magnitude;
        loaded.insert(b);
      } else {
        note.requested -= r.magnitude;
      }
    };
    auto face_resultant = [&](const auto& pts) {
      if constexpr (D == 2)
        return segment_pressure(w, unit_weight, pts[0], pts[1]);
      else
        return polygon_pressure(w, unit_weight, pts);
    };
    for (int b = 0; b < m.num_blocks(); ++b) {
      if (!m.is_active(b)) continue;
      const auto& s = m.shape(b);
      if constexpr (D == 2) {
        const auto& o = s.outline;
        for (std::size_t e = 0; e < o.size(); ++e) {
          const Eigen::Vector2d a = o[e], c = o[(e + 1) % o.size()];
          const Eigen::Vector2d t = c - a;
          if (!(t.norm() > 0)) continue;
          const vec n_out = vec(t.y(), -t.x()).normalized();
          if (closed_face && closed_face(as3(vec(0.5 * (a + c))), as3(n_out))) continue;
          const std::vector<Eigen::Vector2d> pts{a, c};
          push(b, n_out, face_resultant(pts), 1.0);
        }
      } else {
        for (const auto& f : s.body.faces) {
          if (f.loop.size() < 3) continue;
          Eigen::Vector3d mid = Eigen::Vector3d::Zero();
          for (const auto& v : f.loop)
            mid += v;
          mid /= static_cast<double>(f.loop.size());
          if (closed_face && closed_face(mid, f.normal)) continue;
          push(b, f.normal, face_resultant(f.loop), 1.0);
        }
      }
    }
    // The shared patches carry their water at the lump points: take them off both faces.
    std::vector<block_shape<Space>> shapes;
    shapes.reserve(static_cast<std::size_t>(m.num_blocks()));
    for (int b = 0; b < m.num_blocks(); ++b)
      shapes.push_back(m.shape(b));
    for (const auto& p : detect_contacts(shapes, m.detection())) {
      if (!m.is_active(p.a) || !m.is_active(p.b)) continue;
      pressure_resultant<D> r;
      if constexpr (D == 2) {
        const std::vector<Eigen::Vector2d> pts{p.centroid + p.outline[0].x() * p.tangent,
                                               p.centroid + p.outline[1].x() * p.tangent};
        r = face_resultant(pts);
      } else {
        const Eigen::Vector3d t2 = p.normal.cross(p.tangent);
        std::vector<Eigen::Vector3d> pts;
        for (const auto& q : p.outline)
          pts.push_back(p.centroid + q.x() * p.tangent + q.y() * t2);
        r = face_resultant(pts);
      }
      // Block a's face has outward normal n, block b's -n (a closed face was never loaded).
      if (!closed_face || !closed_face(as3(p.centroid), as3(p.normal)))
        push(p.a, p.normal, r, -1.0);
      if (!closed_face || !closed_face(as3(p.centroid), as3(vec(-p.normal))))
        push(p.b, vec(-p.normal), r, -1.0);
    }
  }
};

} // namespace fdem
