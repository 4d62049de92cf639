// A pattern of reinforcement in plane strain: rows of one element at a spacing down a face
// ("4 rows of 6 m bolts at 2 m"), each row's head on the face and the element plunging into
// the rock behind it.
#pragma once

#include "fdem/blocks/space.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/geometry/polygon.hpp"
#include "fdem/reinforcement/element.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <string>
#include <vector>

namespace fdem {

/// Rows of `element` (its head and direction are set per row) down the face from `face_top` to
/// `face_toe`: row k's head is `first_row + k row_spacing` metres down the face from its top,
/// the element plunging `plunge` below the horizontal into the rock.
struct reinforcement_pattern {
  std::string name;
  reinforcement_element<plane_strain> element; ///< everything but head and direction
  Eigen::Vector2d face_top = Eigen::Vector2d::Zero(), face_toe = Eigen::Vector2d::Zero();
  int rows = 0;
  double first_row = 0;   ///< [m] down the face from its top to the first row
  double row_spacing = 0; ///< [m] along the face between rows
  double plunge = 0;      ///< [rad] below the horizontal, in [0, pi/2)
};

/// The pattern's elements, named "<name> row k" (k from 1). The rock side of the face is where a
/// point just behind the face's middle lies in an active block. Refuses, naming the pattern and
/// the key, a pattern with no rows, a face of no length, rows that run off the face, a plunge
/// outside [0, 90) degrees, or a face with no rock behind it.
template <class Model>
std::vector<reinforcement_element<plane_strain>> expand_pattern(const reinforcement_pattern& p,
                                                                const Model& m) {
  static_assert(Model::D == 2, "patterns are rows down a plane-strain face");
  constexpr double pi = 3.14159265358979323846;
  const std::string who = " (pattern " + (p.name.empty() ? std::string("unnamed") : p.name) + ")";
  auto fail = [&](const char* key, double v, const std::string& why) {
    detail::require(false, key, v, (why + who).c_str());
  };
  if (p.rows < 1) fail("pattern rows", p.rows, "must be >= 1");
  if (!(p.face_top.allFinite() && p.face_toe.allFinite()))
    fail("pattern face_top / face_toe [m]", NAN, "must be finite points (y, z)");
  const Eigen::Vector2d down = p.face_toe - p.face_top;
  const double face = down.norm();
  if (!(face > 0)) fail("pattern face length [m]", face, "the face's top and toe must differ");
  if (!(std::isfinite(p.first_row) && p.first_row >= 0))
    fail("pattern first_row [m]", p.first_row, "must be finite and >= 0");
  if (p.rows > 1 && !(std::isfinite(p.row_spacing) && p.row_spacing > 0))
    fail("pattern row_spacing [m]", p.row_spacing, "must be finite and > 0");
  const double last = p.first_row + (p.rows - 1) * (p.rows > 1 ? p.row_spacing : 0.0);
  if (last > face * (1 + 1e-12))
    fail("pattern rows", p.rows,
         "run off the face: the last row would be " + detail::format_number(last) +
             " m down a face of " + detail::format_number(face) + " m");
  if (!(std::isfinite(p.plunge) && p.plunge >= 0 && p.plunge < 0.5 * pi))
    fail("pattern plunge [deg]", p.plunge * 180 / pi, "must be in [0, 90)");
  // The rock side: a point 5 cm behind the face's middle, horizontally, inside an active block.
  const Eigen::Vector2d mid = 0.5 * (p.face_top + p.face_toe);
  auto rock_at = [&](const Eigen::Vector2d& x) {
    for (int b = 0; b < m.num_blocks(); ++b)
      if (m.is_active(b) && geometry::contains(m.shape(b).outline, x, 1e-9)) return true;
    return false;
  };
  const double probe = std::min(0.05, 0.25 * face);
  const bool plus = rock_at(mid + Eigen::Vector2d(probe, 0)),
             minus = rock_at(mid - Eigen::Vector2d(probe, 0));
  if (plus == minus)
    fail("pattern face_top / face_toe [m]", face,
         plus ? "is not a face: there is rock on both sides of it"
              : "is not a rock face: there is no rock behind it");
  std::vector<reinforcement_element<plane_strain>> out;
  for (int k = 0; k < p.rows; ++k) {
    auto e = p.element;
    e.name = (p.name.empty() ? std::string("pattern") : p.name) + " row " + std::to_string(k + 1);
    e.head = p.face_top + (p.first_row + k * p.row_spacing) / face * down;
    e.direction = plunging_direction(p.plunge, plus);
    e.validate();
    out.push_back(e);
  }
  return out;
}

} // namespace fdem
