// The pseudo-static earthquake: body forces kh W horizontally (out of the face by default) and
// kv W vertically on every free block, in every stage or from a given stage on (Hoek & Bray's
// seismic coefficient; UDEC's and 3DEC's pseudo-static loading).
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/effects/block_loads.hpp"

#include <Eigen/Core>

#include <cmath>
#include <string>

namespace fdem {

/// A pseudo-static earthquake. On each free block of real mass m at a stage >= from_stage: the
/// force m |g| (kh h + kv e_z) through its centroid, h the horizontal unit `direction`, kv > 0
/// upward (as lem::seismic: the sense that lightens the block, leaving (1 - kv) W to hold it
/// down, Hoek & Bray's plane failure), kv < 0 downward.
struct pseudo_static {
  static constexpr const char* name = "pseudo_static";
  double kh = 0.0; ///< horizontal seismic coefficient, in [0, 1)
  double kv = 0.0; ///< vertical seismic coefficient, in (-1, 1), positive upward
  /// Horizontal direction of the kh force in model axes (normalised here): out of the face by
  /// default, -y in the section frame; any azimuth in 3D (see azimuth()); x = 0 in plane strain.
  Eigen::Vector3d direction = Eigen::Vector3d(0, -1, 0);
  int from_stage = 0; ///< first stage the earthquake acts in (0: every stage)

  /// The horizontal direction at `angle` [rad] from -y (out of the face) turning toward +x.
  static Eigen::Vector3d azimuth(double angle) {
    detail::require_finite("pseudo_static azimuth [rad]", angle);
    return {std::sin(angle), -std::cos(angle), 0.0};
  }

  /// Throws invalid_parameter naming the field for kh outside [0, 1), kv outside (-1, 1), NaN,
  /// and for a direction that is not horizontal or is zero.
  void validate() const {
    detail::require(std::isfinite(kh) && kh >= 0 && kh < 1, "pseudo_static.kh", kh,
                    "must be in [0, 1)");
    detail::require(std::isfinite(kv) && kv > -1 && kv < 1, "pseudo_static.kv", kv,
                    "must be in (-1, 1) (positive upward)");
    detail::require(direction.allFinite() && direction.head<2>().norm() > 0 &&
                        std::abs(direction.z()) <= 1e-12 * direction.norm(),
                    "pseudo_static.direction", direction.transpose(),
                    "must be a nonzero horizontal vector (z = 0)");
    detail::require(from_stage >= 0, "pseudo_static.from_stage", from_stage, "must be >= 0");
  }

  /// Whether it acts at `stage`.
  bool acts_at(int stage) const { return stage >= from_stage && (kh != 0 || kv != 0); }

  /// Adds the body forces of `stage` on the free blocks of `m` to `out`, with one note.
  template <class Model>
  void add_loads(const Model& m, int stage, block_loads<typename Model::space>& out,
                 effects_report& report) const {
    validate();
    if (!acts_at(stage)) return;
    constexpr int D = Model::space::dim;
    const double g = detail::vertical_gravity(m.gravity(), name);
    const Eigen::Vector3d h = direction.normalized();
    if constexpr (D == 2)
      detail::require(std::abs(h.x()) <= 1e-12, "pseudo_static.direction", direction.transpose(),
                      "must have x = 0 in plane strain (the section is the y-z plane)");
    const Eigen::Vector3d a = kh * h + kv * Eigen::Vector3d::UnitZ();
    typename block_loads<typename Model::space>::vec unit;
    if constexpr (D == 2)
      unit = a.tail<2>();
    else
      unit = a;
    load_note note;
    note.effect = name;
    note.what = "kh " + std::to_string(kh) + ", kv " + std::to_string(kv);
    for (int b : m.free_blocks()) {
      const double w = m.real_mass(b) * g;
      out.add_force(b, w * unit);
      note.requested += w * a.norm();
      ++note.blocks;
    }
    note.placed = note.requested;
    report.notes.push_back(note);
  }
};

} // namespace fdem
