// Tilt-table scene files: a `[tilt]` table (TOML) read into a tilt_slope and its tilt schedule
// (fdem/scene/tilt_table.hpp, fdem/integrate/tilt.hpp). A file starts from one of Table 2's
// cases (`case = 1..5`) or describes its parts (`[tilt.front]`, `[tilt.back]`) and overrides any
// key; units are in the key names. A tilt slope is laid blocks on a table, not a jointed section:
// a tilt file has only a top-level `name` and `[tilt]`. Needs toml++ (fdem/io/toml_reader.hpp).
// docs/TILT.md lists the keys.
#pragma once

#include "fdem/integrate/tilt.hpp"
#include "fdem/io/toml_reader.hpp"
#include "fdem/scene/tilt_table.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace fdem::io {

/// A parsed tilt file: the slope, the schedule, and whether a fresh-model bisection confirms
/// the march's angle.
struct tilt_document {
  std::string name = "tilt";
  std::string source;
  tilt_slope slope;
  tilt_options options;
  bool fresh_check = true;
};

/// The schedule the examples use (docs/TILT.md): 1 deg, then 0.1 deg; 400,000 steps an angle;
/// energy windows of 1000 steps.
inline tilt_options default_tilt_options() {
  tilt_options t;
  t.relax.max_steps = 400000;
  t.relax.energy_window_steps = 1000;
  return t;
}

namespace detail {

inline void read_tilt_part(toml_table_reader& r, tilt_part& p) {
  p.block_length = r.number("block_length_m", p.block_length, value_range::positive(), "m");
  p.block_height = r.number("block_height_m", p.block_height, value_range::positive(), "m");
  p.length = r.number("length_m", p.length, value_range::positive(), "m");
  p.joints = static_cast<tilt_joints>(
      r.choice("joints", static_cast<int>(p.joints), {"persistent", "stepped"}));
  p.front =
      static_cast<tilt_front>(r.choice("front", static_cast<int>(p.front), {"staircase", "flush"}));
  r.finish();
}

} // namespace detail

/// Reads a `[tilt]` table. Throws scene_file_error naming the key, its line and column.
inline tilt_document read_tilt_table(toml_table_reader& r) {
  tilt_document d;
  const auto c = r.integer("case", 0, 0, 5);
  if (c > 0) d.slope = paper_tilt_case(static_cast<int>(c));
  if (c == 0) {
    d.slope.interface = tilt_interface();
    if (!r.has("front")) r.fail_table("give case = 1..5 (Table 2) or a [tilt.front] table");
  }
  auto& s = d.slope;
  s.height = r.number("height_m", s.height, value_range::positive(), "m");
  s.density = r.number("density_kg_per_m3", s.density, value_range::positive(), "kg/m^3");
  auto& j = s.interface;
  j.friction_angle = r.angle("friction_deg", j.friction_angle, value_range::half_open(0, 90));
  j.cohesion = r.number("cohesion_pa", j.cohesion, value_range::non_negative(), "Pa");
  j.tensile_strength =
      r.number("tensile_pa", j.tensile_strength, value_range::non_negative(), "Pa");
  j.normal_stiffness = r.scaled("normal_stiffness_gpa_per_m", j.normal_stiffness, 1e9,
                                value_range::positive(), "GPa/m");
  j.shear_stiffness = r.scaled("shear_stiffness_gpa_per_m", j.shear_stiffness, 1e9,
                               value_range::positive(), "GPa/m");
  if (auto f = r.table("front")) detail::read_tilt_part(*f, s.front);
  if (auto b = r.table("back")) {
    if (!s.back)
      s.back = tilt_part{0.05, 0.05, tilt_joints::persistent, tilt_front::staircase, 0.3};
    detail::read_tilt_part(*b, *s.back);
  }
  auto& t = d.options;
  t = default_tilt_options();
  const value_range tilt_range = value_range::half_open(0, 90);
  t.start = r.angle("start_deg", t.start, tilt_range);
  t.coarse_step = r.angle("coarse_step_deg", t.coarse_step, {0, 90, true, false});
  t.resolution = r.angle("resolution_deg", t.resolution, {0, 90, true, false});
  t.max_angle = r.angle("max_deg", t.max_angle, {0, 90, true, true});
  t.relax.max_steps = r.integer("max_steps", t.relax.max_steps, 1, 1000000000LL);
  read_initial_state(r, t.initial);
  d.fresh_check = r.boolean("fresh_check", d.fresh_check);
  r.finish();
  try {
    s.validate();
    t.validate();
  } catch (const invalid_parameter& e) {
    r.fail_table(e.what());
  }
  return d;
}

/// Parses tilt-file text (`name` and `[tilt]` at the top level).
inline tilt_document parse_tilt_string(std::string_view text,
                                       const std::string& source_name = "<string>") {
  const toml::table root = parse_toml(text, source_name);
  toml_table_reader top(root, "");
  const std::string name = top.string("name", "tilt");
  auto t = top.table("tilt");
  if (!t) top.fail_table("no [tilt] table: a tilt file describes its slope there");
  top.finish();
  tilt_document d = read_tilt_table(*t);
  d.name = name;
  d.slope.name = name;
  d.source = source_name;
  return d;
}

/// Reads and parses a tilt file. Throws scene_file_error (also when it cannot be read).
inline tilt_document parse_tilt_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw scene_file_error("fdem: cannot read tilt file '" + path + "': " + std::strerror(errno),
                           "", 0, 0);
  std::ostringstream text;
  text << in.rdbuf();
  return parse_tilt_string(text.str(), path);
}

} // namespace fdem::io
