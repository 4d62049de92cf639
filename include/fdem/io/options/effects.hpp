// The scene file's effects as scene options (fdem/io/scene_option.hpp): `[water]` (a phreatic
// surface and the water's unit weight: joint water pressure and water against free faces),
// `[seismic]` (pseudo-static kh and kv) and `[[loads]]` (surcharge line loads and pressures on the
// ground surface). Their values are fdem's effect types in scene.options
// (fdem/scene/scene_effects.hpp); docs/SCENES.md lists every key.
#pragma once

#include "fdem/io/scene_option.hpp"
#include "fdem/scene/scene_effects.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace fdem::io {

namespace detail {

/// The section's extent in y [y_min, y_max] and z [z_min, z_max].
struct section_extent {
  double y0 = HUGE_VAL, y1 = -HUGE_VAL, z0 = HUGE_VAL, z1 = -HUGE_VAL;
};
inline section_extent extent_of(const fdem::scene& s) {
  section_extent e;
  for (const auto& v : s.section) {
    e.y0 = std::min(e.y0, v.x());
    e.y1 = std::max(e.y1, v.x());
    e.z0 = std::min(e.z0, v.y());
    e.z1 = std::max(e.z1, v.y());
  }
  return e;
}

inline std::string interval_text(double a, double b) {
  return "[" + number_text(a) + ", " + number_text(b) + "]";
}

/// The notes of effect `name` in a check's effect report, as "blocks touched" rows and warnings
/// for an item that touches no block.
inline void describe_notes(const scene_facts* facts, const char* effect, const std::string& what,
                           option_report& r) {
  if (!facts) return;
  for (const auto& n : facts->effects.notes)
    if (n.effect == effect && !n.touched()) r.warn(what + " touches no block: it loads nothing");
}

} // namespace detail

/// `[water]`: a phreatic surface, `level_m` (a horizontal level) or `points_m` (a polyline
/// [[y, z_w], ...] with y strictly increasing, within the section's y range), the water's unit
/// weight, the first stage with water and whether free faces are loaded.
struct water_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    auto t = top.table("water");
    if (!t) return;
    const auto& s = doc.scene;
    const auto box = detail::extent_of(s);
    const bool level = t->has("level_m"), line = t->has("points_m");
    if (level == line)
      t->fail_table("give exactly one of level_m (a horizontal water level, m) and points_m (the "
                    "surface as [[y, z_w], ...] points, m)");
    water_table table = water_table::level(0.0);
    if (level) {
      table = water_table::level(t->number("level_m", 0.0, value_range::any(), "m"));
    } else {
      const auto pts = t->points("points_m", 2, 10000);
      std::vector<Eigen::Vector2d> p;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const auto& [y, z] = pts[i];
        const std::string key = "points_m[" + std::to_string(i + 1) + "]";
        const auto* arr = t->table().get("points_m")->as_array();
        if (i > 0 && !(y > pts[i - 1].first))
          t->fail((*arr)[i], key,
                  "y must increase from point to point (the surface must be single-valued: one "
                  "z_w above each y)");
        if (y < box.y0 - 1e-9 || y > box.y1 + 1e-9)
          t->fail((*arr)[i], key,
                  "leaves the section: y must be within the section's " +
                      detail::interval_text(box.y0, box.y1) +
                      " m (beyond its ends the surface keeps its end levels)");
        p.emplace_back(y, z);
      }
      table = water_table::section(std::move(p));
    }
    joint_water w = joint_water::with(std::move(table));
    w.unit_weight =
        t->scaled("gamma_w_kn_per_m3", w.unit_weight, 1e3, value_range::positive(), "kN/m^3");
    w.from_stage = static_cast<int>(t->integer("from_stage", 0, 0, 100000));
    w.free_faces = t->boolean("free_faces", true);
    w.closed_face = scene_closed_faces(s);
    t->finish();
    doc.scene.options.set(scene_effect_names::water, std::move(w));
  }
  static void validate(const fdem::scene& s) {
    if (const auto* w = scene_water(s)) w->validate();
  }
  static void describe(const fdem::scene& s, const scene_facts* facts, option_report& r) {
    const auto* w = scene_water(s);
    if (!w) return;
    const auto& t = w->tables.front();
    std::string text;
    if (t.is_level()) {
      text = "level z_w " + check_number(t.points().front().y()) + " m";
    } else {
      text = "surface through " + std::to_string(t.points().size()) + " points (z_w " +
             check_number(t.points().front().y()) + " to " + check_number(t.points().back().y()) +
             " m)";
    }
    text += ", gamma_w " + check_number(w->unit_weight / 1e3) + " kN/m^3" +
            (w->from_stage > 0 ? ", from stage " + std::to_string(w->from_stage) : "") +
            (w->free_faces ? ", joints and free faces" : ", joints only");
    r.row("water", text);
    detail::describe_notes(facts, joint_water::name, "the water surface", r);
  }
  static void name_combination(const fdem::scene& s, std::vector<std::string>& parts) {
    if (scene_water(s)) parts.emplace_back("joint_water");
  }
};

/// `[seismic]`: the pseudo-static coefficients kh (horizontal, out of the face, or at
/// azimuth_deg in 3D) and kv (up, or down with kv_down), from a stage on.
struct seismic_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    auto t = top.table("seismic");
    if (!t) return;
    pseudo_static q;
    q.kh = t->number("kh", 0.0, value_range::half_open(0, 1));
    q.kv = t->number("kv", 0.0, value_range::half_open(0, 1));
    if (t->choice("kv_direction", 0, {"up", "down"}) == 1) q.kv = -q.kv; // fdem's kv: + up
    if (t->has("azimuth_deg")) {
      if (runs_plane_strain(doc.scene))
        t->fail(t->node_of("azimuth_deg"), "azimuth_deg",
                "is for 3D scenes only (in plane strain kh acts out of the face, -y)");
      q.direction = pseudo_static::azimuth(t->angle("azimuth_deg", 0.0, {-180, 180, false, false}));
    }
    q.from_stage = static_cast<int>(t->integer("from_stage", 0, 0, 100000));
    t->finish();
    doc.scene.options.set(scene_effect_names::seismic, q);
  }
  static void validate(const fdem::scene& s) {
    if (const auto* q = scene_seismic(s)) q->validate();
  }
  static void describe(const fdem::scene& s, const scene_facts*, option_report& r) {
    const auto* q = scene_seismic(s);
    if (!q) return;
    r.row("seismic", "kh " + check_number(q->kh) + ", kv " + check_number(std::abs(q->kv)) +
                         (q->kv < 0 ? " (down)" : " (up)") +
                         (q->from_stage > 0 ? ", from stage " + std::to_string(q->from_stage)
                                            : std::string(", every stage")));
  }
  static void name_combination(const fdem::scene& s, std::vector<std::string>& parts) {
    if (scene_seismic(s)) parts.emplace_back("pseudo_static");
  }
};

/// `[[loads]]`: surcharge on the ground surface, each a line load (`y_m`, `force_kn_per_m`) or a
/// pressure (`y0_m`, `y1_m`, `pressure_kpa`), in 3D over x0_m..x1_m, from a stage on.
struct loads_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    if (!top.has("loads")) return;
    const auto box = detail::extent_of(doc.scene);
    const bool ps = runs_plane_strain(doc.scene);
    std::vector<surcharge> out;
    for (auto& t : top.tables("loads", 1, 1000)) {
      surcharge one;
      const int kind = t.choice("kind", -1, {"line", "pressure"});
      if (kind < 0) t.fail_table("kind is required: \"line\" (a line load) or \"pressure\"");
      auto on_ground = [&](const char* key, double fallback) {
        if (!t.has(key))
          t.fail_table(std::string(key) +
                       " is required for kind = " + (kind == 0 ? "\"line\"" : "\"pressure\""));
        const double y = t.number(key, fallback, value_range::any(), "m");
        if (y < box.y0 - 1e-9 || y > box.y1 + 1e-9)
          t.fail(t.node_of(key), key,
                 "is off the ground surface: must be within the section's y range " +
                     detail::interval_text(box.y0, box.y1) + " m");
        return y;
      };
      double x0 = -HUGE_VAL, x1 = HUGE_VAL;
      if (t.has("x0_m") || t.has("x1_m")) {
        if (ps)
          t.fail(t.node_of(t.has("x0_m") ? "x0_m" : "x1_m"), t.has("x0_m") ? "x0_m" : "x1_m",
                 "is for 3D scenes only (in plane strain a load is per metre of x)");
        x0 = t.number("x0_m", 0.0, value_range::closed(0, doc.scene.length_x), "m");
        x1 = t.number("x1_m", doc.scene.length_x, value_range::closed(0, doc.scene.length_x), "m");
        if (!(x1 > x0))
          t.fail(t.node_of("x1_m"), "x1_m",
                 "must exceed x0_m = " + detail::number_text(x0) + " (a load of zero extent)");
      }
      if (kind == 0) {
        line_load l;
        l.y = on_ground("y_m", 0.0);
        l.force = t.scaled("force_kn_per_m", 0.0, 1e3, value_range::positive(), "kN/m");
        if (!(l.force > 0)) t.fail_table("force_kn_per_m is required for kind = \"line\" (> 0)");
        l.x0 = x0;
        l.x1 = x1;
        one.lines.push_back(l);
      } else {
        pressure_load p;
        p.y0 = on_ground("y0_m", 0.0);
        p.y1 = on_ground("y1_m", 0.0);
        if (!(p.y1 > p.y0))
          t.fail(t.node_of("y1_m"), "y1_m",
                 "must exceed y0_m = " + detail::number_text(p.y0) +
                     " (a pressure of zero extent)");
        p.pressure = t.scaled("pressure_kpa", 0.0, 1e3, value_range::positive(), "kPa");
        if (!(p.pressure > 0))
          t.fail_table("pressure_kpa is required for kind = \"pressure\" (> 0)");
        p.x0 = x0;
        p.x1 = x1;
        one.pressures.push_back(p);
      }
      one.from_stage = static_cast<int>(t.integer("from_stage", 0, 0, 100000));
      t.finish();
      out.push_back(one);
    }
    doc.scene.options.set(scene_effect_names::loads, std::move(out));
  }
  static void validate(const fdem::scene& s) {
    if (const auto* l = scene_loads(s))
      for (const auto& one : *l)
        one.validate();
  }
  static void describe(const fdem::scene& s, const scene_facts* facts, option_report& r) {
    const auto* l = scene_loads(s);
    if (!l) return;
    std::string text;
    for (std::size_t k = 0; k < l->size(); ++k) {
      const auto& one = (*l)[k];
      std::string item;
      for (const auto& a : one.lines)
        item = check_number(a.force / 1e3) + " kN/m at y " + check_number(a.y) + " m";
      for (const auto& p : one.pressures)
        item = check_number(p.pressure / 1e3) + " kPa over y " + check_number(p.y0) + ".." +
               check_number(p.y1) + " m";
      if (one.from_stage > 0) item += " from stage " + std::to_string(one.from_stage);
      text += (text.empty() ? "" : "; ") + item;
    }
    r.row("loads", text);
    if (!facts) return;
    for (std::size_t k = 0; k < facts->effects.notes.size(); ++k) {
      const auto& n = facts->effects.notes[k];
      if (n.effect != std::string(surcharge::name)) continue;
      if (!n.touched())
        r.warn("a load (" + n.what + ") touches no block: it loads nothing");
      else if (!n.complete())
        r.warn("a load (" + n.what + ") is partly off the ground: " +
               check_number(n.placed / std::max(n.requested, 1e-300) * 100) + " % of it placed");
    }
  }
  static void name_combination(const fdem::scene& s, std::vector<std::string>& parts) {
    if (scene_loads(s)) parts.emplace_back("surcharge");
  }
};

} // namespace fdem::io
