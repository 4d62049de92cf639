// The scene file's reinforcement as a scene option (fdem/io/scene_option.hpp): `[[bolts]]`
// tables (rock bolts, cables and anchors in plane strain) with their `[[bolts.pattern]]` rows;
// docs/SCENES.md lists every key. Where an element runs through the rock (its head in the rock,
// the joints it crosses) is checked when the model is built
// (fdem/excavation/scene_reinforcement.hpp).
#pragma once

#include "fdem/io/scene_option.hpp"
#include "fdem/reinforcement/element.hpp"
#include "fdem/reinforcement/pattern.hpp"

#include <cmath>
#include <string>

namespace fdem::io {

namespace detail {
/// A point [y, z] in metres (required).
inline Eigen::Vector2d read_point(toml_table_reader& r, const char* key) {
  if (!r.has(key)) r.fail_table(std::string(key) + " = [y, z] is required");
  const toml::array* a = r.array(key, 2, 2);
  Eigen::Vector2d v;
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& e = (*a)[k];
    if (const auto* iv = e.as_integer())
      v(static_cast<int>(k)) = static_cast<double>(iv->get());
    else if (const auto* fv = e.as_floating_point())
      v(static_cast<int>(k)) = fv->get();
    else
      r.fail(e, key, "must be a pair of numbers [y, z] in metres");
    if (!std::isfinite(v(static_cast<int>(k)))) r.fail(e, key, "must be finite");
  }
  return v;
}

/// A [[bolts]] table: the element's properties, a single element at head_m, and its
/// [[bolts.pattern]] rows. Checks what the file alone can say (every value's range, the bonded
/// length against the length, pretension, rows against the face's length); where the element
/// runs through the rock is checked when the model is built.
inline scene_bolt read_bolt(toml_table_reader& r, std::size_t index) {
  scene_bolt b;
  auto& e = b.element;
  e.name = r.string("name", "bolts[" + std::to_string(index + 1) + "]");
  auto required = [&](const char* key) {
    if (!r.has(key)) r.fail_table(std::string(key) + " is required");
  };
  for (const char* key : {"length_m", "axial_stiffness_mn_per_m", "axial_capacity_kn",
                          "shear_stiffness_mn_per_m", "shear_capacity_kn"})
    required(key);
  e.length = r.number("length_m", 0, value_range::positive(), "m");
  e.bonded_length = r.number("bonded_length_m", e.length, value_range::positive(), "m");
  if (e.bonded_length > e.length)
    r.fail(r.node_of("bonded_length_m"), "bonded_length_m",
           "must not exceed length_m = " + number_text(e.length) + " m");
  e.spacing = r.number("spacing_m", 1.0, value_range::positive(), "m");
  e.axial_stiffness = r.scaled("axial_stiffness_mn_per_m", 0, 1e6, value_range::positive(), "MN/m");
  e.axial_capacity = r.scaled("axial_capacity_kn", 0, 1e3, value_range::positive(), "kN");
  e.shear_stiffness = r.scaled("shear_stiffness_mn_per_m", 0, 1e6, value_range::positive(), "MN/m");
  e.shear_capacity = r.scaled("shear_capacity_kn", 0, 1e3, value_range::positive(), "kN");
  e.pretension = r.scaled("pretension_kn", 0, 1e3, value_range::non_negative(), "kN");
  if (e.pretension > e.axial_capacity)
    r.fail(r.node_of("pretension_kn"), "pretension_kn",
           "must not exceed axial_capacity_kn = " + number_text(e.axial_capacity / 1e3) + " kN");
  if (e.pretension > 0 && e.bonded_length >= e.length)
    r.fail(r.node_of("pretension_kn"), "pretension_kn",
           "needs a free length (bonded_length_m < length_m): a fully grouted bolt is not "
           "tensioned");
  e.install_stage = static_cast<int>(r.integer("install_stage", 0, 0, 100000));
  e.failure = r.choice("failure", 0, {"yield", "rupture"}) == 1 ? reinforcement_failure::rupture
                                                                : reinforcement_failure::yield;
  if (r.has("head_m")) {
    b.placed = true;
    e.head = read_point(r, "head_m");
    const double plunge = r.angle("plunge_deg", 0.0, {-90, 90, true, true});
    const bool plus = r.choice("toward", 0, {"+y", "-y"}) == 0;
    e.direction = plunging_direction(plunge, plus);
  } else {
    for (const char* key : {"plunge_deg", "toward"})
      if (r.has(key))
        r.fail(r.node_of(key), key,
               "is read only with head_m (a single element); a pattern has "
               "its own plunge_deg");
  }
  auto patterns = r.tables("pattern", 0, 1000);
  for (auto& t : patterns) {
    reinforcement_pattern p;
    p.name = t.string("name", e.name);
    p.element = e;
    p.face_top = read_point(t, "face_top_m");
    p.face_toe = read_point(t, "face_toe_m");
    if (!t.has("rows")) t.fail_table("rows is required");
    p.rows = static_cast<int>(t.integer("rows", 1, 1, 10000));
    if (p.rows > 1 && !t.has("row_spacing_m"))
      t.fail_table("row_spacing_m is required with rows > 1");
    p.row_spacing = t.number("row_spacing_m", 0.0, value_range::positive(), "m");
    p.first_row = t.number("first_row_m", 0.5 * p.row_spacing, value_range::non_negative(), "m");
    p.plunge = t.angle("plunge_deg", 0.0, value_range::half_open(0, 90));
    const double face = (p.face_toe - p.face_top).norm();
    const double last = p.first_row + (p.rows - 1) * p.row_spacing;
    if (!(face > 0)) t.fail(t.node_of("face_toe_m"), "face_toe_m", "must differ from face_top_m");
    if (last > face * (1 + 1e-12))
      t.fail(t.node_of("rows"), "rows",
             "runs off the face: the last row would be " + number_text(last) +
                 " m down a face of " + number_text(face) + " m (face_top_m to face_toe_m)");
    t.finish();
    b.patterns.push_back(p);
  }
  if (!b.placed && b.patterns.empty())
    r.fail_table("places no element: give head_m (one element) or [[bolts.pattern]] tables");
  r.finish();
  return b;
}

} // namespace detail

/// `[[bolts]]`: the scene's reinforcement elements, each a single element at `head_m` or rows of
/// `[[bolts.pattern]]`.
struct bolts_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    if (!top.has("bolts")) return;
    auto bolts = top.tables("bolts", 1, 1000);
    doc.scene.bolts.clear();
    for (std::size_t i = 0; i < bolts.size(); ++i)
      doc.scene.bolts.push_back(detail::read_bolt(bolts[i], i));
  }
  static void name_combination(const fdem::scene& s, std::vector<std::string>& parts) {
    if (!s.bolts.empty()) parts.emplace_back("reinforcement");
  }
};

} // namespace fdem::io
