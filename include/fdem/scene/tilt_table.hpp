// Tilt-table slopes of Sect. 5 (Tables 2-3, Fig. 14): granite blocks laid in layers on a fixed
// table, in plane strain. Frame: the table's top is z = 0 and stays horizontal in the model; the
// tilt turns gravity (fdem/integrate/tilt.hpp), so "downhill" is -y and the slope's front faces
// -y. Joint set 3 (bedding, parallel to the table) is every layer's top and bottom; set 1
// (perpendicular to the table, across the slope) the joints between blocks of a layer; set 2
// (vertical, along the slope, 0.1 m) is normal to x and carries no load in plane strain.
// docs/TILT.md gives the reading of the paper behind the presets and its alternatives.
#pragma once

#include "fdem/blocks/block_shape.hpp"
#include "fdem/blocks/space.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/model/model.hpp"
#include "fdem/rockmass/domain.hpp"
#include "fdem/rockmass/material.hpp"

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace fdem {

/// How the joints perpendicular to the table run from layer to layer.
enum class tilt_joints {
  persistent, ///< aligned in every layer: through-going columns
  stepped     ///< layers offset by half a block: no joint runs through two layers
};

/// The front of a stepped part: every layer set back by half a block from the one below (a
/// staircase), or vertical, every other layer starting with a half block (as a bricklayer ends a
/// wall). Layers offset without the half blocks would leave every other front block resting on
/// half its base, at the limit of toppling on a level table.
enum class tilt_front { staircase, flush };

inline const char* to_string(tilt_joints j) {
  return j == tilt_joints::persistent ? "persistent" : "stepped";
}
inline const char* to_string(tilt_front f) {
  return f == tilt_front::staircase ? "staircase" : "flush";
}

/// A part of a slope: layers of equal rectangular blocks over a base length along y. A stepped
/// part's layers end flush at the back (a half block closes the layers that need one).
struct tilt_part {
  double block_length = 0.2; ///< [m] along the table (y): joint set 1's spacing
  double block_height = 0.1; ///< [m] perpendicular to the table (z): joint set 3's spacing
  tilt_joints joints = tilt_joints::persistent;
  tilt_front front = tilt_front::staircase; ///< stepped parts only
  double length = 0.6;                      ///< [m] base length along y
};

/// A tilt-table slope: a front part from y = 0 (the downhill edge) and an optional back part
/// behind it, both `height` high, on a fixed table.
struct tilt_slope {
  std::string name = "tilt";
  double height = 0.5; ///< [m] perpendicular to the table
  tilt_part front;
  std::optional<tilt_part> back;
  joint_material interface; ///< every block-block and block-table interface
  double density = 2650.0;  ///< [kg/m^3]

  double total_length() const { return front.length + (back ? back->length : 0.0); }
  void validate() const;
};

/// Granite interfaces of Sect. 5: phi 26 deg, c 2.14 Pa, no tensile strength (dry-laid blocks),
/// kn 1 GPa/m, ks 0.4 GPa/m (docs/TILT.md: under 0.5 m of granite the overlap is 13 um).
inline joint_material tilt_interface() {
  joint_material j;
  j.friction_angle = deg(26.0);
  j.cohesion = 2.14;
  j.tensile_strength = 0.0;
  j.normal_stiffness = 1e9;
  j.shear_stiffness = 0.4e9;
  j.name = "granite interface";
  return j;
}

/// Block sizes of Table 3 in the cross-section: length along the table x height.
struct tilt_block_size {
  double length, height;
};
inline tilt_block_size big_block() { return {0.2, 0.1}; }
inline tilt_block_size medium_block() { return {0.1, 0.1}; }
inline tilt_block_size small_block() { return {0.05, 0.05}; }

/// The blocks of a slope: block 0 is the table (top at z = 0, wider than the slope), then the
/// slope's blocks layer by layer from the bottom, front to back; `part[b]` is 0 for the table, 1
/// for the front part, 2 for the back part.
struct tilt_blocks {
  std::vector<block_shape<plane_strain>> shapes;
  std::vector<int> part;
};

namespace detail {

inline int whole_count(const char* what, double length, double unit) {
  const double n = length / unit;
  const long r = std::lround(n);
  require(r >= 1 && std::abs(n - static_cast<double>(r)) < 1e-9 * std::max(1.0, n), what, length,
          "must be a whole, positive multiple of the block size it is built from");
  return static_cast<int>(r);
}

inline void check_part(const tilt_part& p, const char* which, double height) {
  const std::string w(which);
  require_positive((w + ".block_length [m]").c_str(), p.block_length);
  require_positive((w + ".block_height [m]").c_str(), p.block_height);
  require_positive((w + ".length [m]").c_str(), p.length);
  whole_count((w + ".block_height [m] (slope height over it)").c_str(), height, p.block_height);
  const double half = p.joints == tilt_joints::stepped ? 0.5 * p.block_length : p.block_length;
  whole_count((w + ".length [m]").c_str(), p.length, half);
}

/// Layer k's front along y, relative to the part's front (a staircase sets layers back).
inline double layer_start(const tilt_part& p, int k) {
  if (p.joints == tilt_joints::persistent || p.front == tilt_front::flush) return 0.0;
  return k * 0.5 * p.block_length;
}

/// Length of layer k's first block: half a block on the odd layers of a flush stepped front.
inline double first_block(const tilt_part& p, int k) {
  const bool half = p.joints == tilt_joints::stepped && p.front == tilt_front::flush && k % 2;
  return half ? 0.5 * p.block_length : p.block_length;
}

} // namespace detail

inline void tilt_slope::validate() const {
  detail::require_positive("tilt_slope.height [m]", height);
  detail::require_positive("tilt_slope.density [kg/m^3]", density);
  detail::check_part(front, "tilt_slope.front", height);
  if (back) detail::check_part(*back, "tilt_slope.back", height);
  interface.validate();
  const int layers = detail::whole_count("tilt_slope.height [m]", height, front.block_height);
  const double last_start = detail::layer_start(front, layers - 1);
  detail::require(last_start + 0.5 * front.block_length <= front.length + 1e-12,
                  "tilt_slope.front.length [m]", front.length,
                  "is too short: the top layer of a staircase front must keep at least half a "
                  "block (length >= (layers - 1) / 2 + 1/2 block lengths)");
}

/// The blocks of `s` (validated first).
inline tilt_blocks build_tilt_blocks(const tilt_slope& s) {
  s.validate();
  tilt_blocks out;
  const double L = s.total_length();
  out.shapes.push_back({rectangle(-0.5 * L, -0.1, 1.5 * L, 0.0), {0, 0, 0, 0}});
  out.part.push_back(0);
  auto add = [&](double y0, double z0, double y1, double z1, int part) {
    out.shapes.push_back({rectangle(y0, z0, y1, z1), {0, 0, 0, 0}});
    out.part.push_back(part);
  };
  auto lay = [&](const tilt_part& p, double y_front, int part) {
    const int layers = detail::whole_count("tilt layers", s.height, p.block_height);
    const double y_back = y_front + p.length, eps = 1e-9 * p.block_length;
    for (int k = 0; k < layers; ++k) {
      const double z0 = k * p.block_height, z1 = z0 + p.block_height;
      double y = y_front + detail::layer_start(p, k), next = y + detail::first_block(p, k);
      while (y < y_back - eps) {
        const double y1 = std::min(next, y_back);
        add(y, z0, y1, z1, part);
        y = y1;
        next = y + p.block_length;
      }
    }
  };
  lay(s.front, 0.0, 1);
  if (s.back) lay(*s.back, s.front.length, 2);
  return out;
}

/// The model of `s`: one interface material, the table (block 0) fixed in every DOF.
inline model<plane_strain> build_tilt_model(const tilt_slope& s) {
  auto blocks = build_tilt_blocks(s);
  model<plane_strain> m(std::move(blocks.shapes), {s.interface}, s.density);
  m.fix(0);
  return m;
}

/// The five slopes of Table 2 as read in docs/TILT.md: 0.5 m high (five 0.1 m layers), 0.6 m
/// long; persistent cases with a vertical front, stepped cases with a staircase front; case 5 is
/// case 2's assembly with 0.3 m of small-block columns behind it.
inline tilt_slope paper_tilt_case(int case_number) {
  detail::require(case_number >= 1 && case_number <= 5, "tilt-table case", case_number,
                  "must be 1-5 (Table 2)");
  tilt_slope s;
  s.interface = tilt_interface();
  const bool big = case_number == 1 || case_number == 2 || case_number == 5;
  const auto size = big ? big_block() : medium_block();
  s.front.block_length = size.length;
  s.front.block_height = size.height;
  s.front.joints =
      (case_number == 1 || case_number == 3) ? tilt_joints::persistent : tilt_joints::stepped;
  s.front.length = 0.6;
  if (case_number == 5) {
    tilt_part back;
    back.block_length = small_block().length;
    back.block_height = small_block().height;
    back.joints = tilt_joints::persistent;
    back.length = 0.3;
    s.back = back;
  }
  s.name = "case" + std::to_string(case_number);
  return s;
}

} // namespace fdem
