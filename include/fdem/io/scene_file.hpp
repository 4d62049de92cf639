// Scene files: TOML parsed into fdem::scene (fdem/scene/scene.hpp). Keys carry their units in
// their names (dip_deg, spacing_m, cohesion_mpa, normal_stiffness_gpa_per_m); docs/SCENES.md
// lists every key with its unit, range and default. A file may start from one of the paper's
// scenes (`[preset] name = "table1"`) and override any key. Unknown keys, wrong types and
// out-of-range values are refused with the key, its line and column, the value and what is
// allowed. Parsing only reads: it never builds a model. Needs toml++ (Debian
// libtomlplusplus-dev); the rest of fdem builds without it.
#pragma once

#include "fdem/geometry/polygon.hpp"
#include "fdem/io/toml_reader.hpp"
#include "fdem/rockmass/material.hpp"
#include "fdem/scene/presets.hpp"
#include "fdem/scene/scene.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fdem::io {

/// A parsed scene file: the scene, and the extension tables other programs read ([fos],
/// [tilt], [uncertainty]), kept with their source positions for a toml_table_reader.
struct scene_document {
  fdem::scene scene;
  std::string source;                  ///< the file's path (or the name given to a string)
  std::string preset;                  ///< the preset the file started from ("" = none)
  toml::table root;                    ///< the whole parsed file (for extension readers)
  std::vector<std::string> extensions; ///< extension tables present

  bool has_extension(const std::string& name) const { return root.contains(name); }
  /// A reader of extension table `name` (empty table when absent: every getter's default).
  toml_table_reader extension(const std::string& name) const {
    static const toml::table empty;
    const auto* t = root.get_as<toml::table>(name);
    return toml_table_reader(t ? *t : empty, name);
  }
};

/// Extension tables a scene file may carry for other programs; `fdem check` accepts them,
/// the program named reads them with its own toml_table_reader and finish().
inline const std::vector<std::string>& scene_extension_tables() {
  static const std::vector<std::string> names{"fos", "tilt", "uncertainty"};
  return names;
}

/// One of the paper's scenes a file may start from: its name, what it is, and how its
/// parameters are read from the [preset] table.
struct scene_preset {
  std::string name;
  std::string help;
  std::function<fdem::scene(toml_table_reader&)> make;
};

/// The presets a file may start from (fdem/scene/presets.hpp) and the keys of their [preset]
/// table; a program may add its own to this list before parsing.
inline std::vector<scene_preset>& scene_presets() {
  static std::vector<scene_preset> presets{
      {"sect41",
       "the Sect. 4.1 slope (Figs. 3-6): Fig. 2 at alpha 45 deg, theta 65 deg, set 1 "
       "a joint of cohesion cohesion_mpa (0.13), sets 2-3 intact",
       [](toml_table_reader& r) {
         return presets::sect41({},
                                r.number("cohesion_mpa", 0.13, value_range::non_negative(), "MPa"));
       }},
      {"table1",
       "Table 1 at theta_deg (required): three sets of joints, c 0.2 MPa, phi 30 deg, "
       "tensile_mpa (0.6), stages every resolution_m (1)",
       [](toml_table_reader& r) {
         if (!r.has("theta_deg")) r.fail_table("theta_deg is required for preset \"table1\"");
         const double theta = r.number("theta_deg", 65, {45, 90, true, true}, "deg");
         const double res = r.number("resolution_m", 1.0, value_range::positive(), "m");
         const double t = r.number("tensile_mpa", 0.6, value_range::non_negative(), "MPa");
         return presets::table1(theta, res, t);
       }},
      {"fig13",
       "Fig. 13 at theta_deg (required): one set of joints of cohesion cohesion_mpa "
       "(0.13), search resolution resolution_m (0.5)",
       [](toml_table_reader& r) {
         if (!r.has("theta_deg")) r.fail_table("theta_deg is required for preset \"fig13\"");
         const double theta = r.number("theta_deg", 65, {45, 90, true, true}, "deg");
         const double res = r.number("resolution_m", 0.5, value_range::positive(), "m");
         const double c = r.number("cohesion_mpa", 0.13, value_range::non_negative(), "MPa");
         return presets::fig13(theta, res, c);
       }},
      {"benched_four_sets", "a 3D benched cut with four joint sets (not uniform along x)",
       [](toml_table_reader&) { return presets::benched_four_sets(); }},
      {"wedge_3d", "a 3D wedge of two sets under a 70 deg face",
       [](toml_table_reader&) { return presets::wedge_3d(); }},
  };
  return presets;
}

namespace detail {

inline const std::vector<std::string> boundary_names{"free", "fixed", "roller"};

/// A joint_material's keys (in a set's table, or [intact_rock]) over `base`.
inline joint_material read_material(toml_table_reader& r, joint_material m) {
  const int kind = r.choice("material", -1, {"joint", "intact"});
  if (kind == 0) m = paper_joint();
  if (kind == 1) m = paper_intact_rock();
  m.name = r.string("material_name", m.name);
  m.normal_stiffness = r.scaled("normal_stiffness_gpa_per_m", m.normal_stiffness, 1e9,
                                value_range::positive(), "GPa/m");
  m.shear_stiffness = r.scaled("shear_stiffness_gpa_per_m", m.shear_stiffness, 1e9,
                               value_range::positive(), "GPa/m");
  m.friction_angle = r.angle("friction_deg", m.friction_angle, value_range::half_open(0, 90));
  m.cohesion = r.scaled("cohesion_mpa", m.cohesion, 1e6, value_range::non_negative(), "MPa");
  m.tensile_strength =
      r.scaled("tensile_mpa", m.tensile_strength, 1e6, value_range::non_negative(), "MPa");
  return m;
}

inline persistence_spec read_persistence(toml_table_reader& r, persistence_spec p) {
  p.fraction = r.number("fraction", p.fraction, value_range::open_closed(0, 1));
  p.trace_length = r.number("trace_length_m", p.trace_length, value_range::positive(), "m");
  p.layout = static_cast<persistence_spec::layout_type>(
      r.choice("layout", p.layout, {"regular", "random"}));
  p.stagger = r.number("stagger", p.stagger, value_range::half_open(0, 1));
  p.seed = static_cast<std::uint64_t>(
      r.integer("seed", static_cast<long long>(p.seed), 0, std::numeric_limits<long long>::max()));
  r.finish();
  return p;
}

inline scene_joint_set read_joint_set(toml_table_reader& r, std::size_t index) {
  scene_joint_set s;
  s.name = r.string("name", "set" + std::to_string(index + 1));
  if (!r.has("dip_deg")) r.fail_table("dip_deg is required (degrees from the horizontal, [0, 90])");
  if (!r.has("dip_direction_deg"))
    r.fail_table("dip_direction_deg is required (degrees from +x toward +y, [0, 360))");
  s.dip = r.angle("dip_deg", s.dip, value_range::closed(0, 90));
  s.dip_direction = r.angle("dip_direction_deg", s.dip_direction, value_range::half_open(0, 360));
  s.spacing = r.number("spacing_m", s.spacing, value_range::positive(), "m");
  s.offset = r.number("offset_m", s.offset, value_range::any(), "m");
  s.material = read_material(r, s.material);
  if (auto p = r.table("persistence")) s.persistence = read_persistence(*p, s.persistence);
  r.finish();
  return s;
}

inline geometry::polygon read_polygon(toml_table_reader& r, const char* key) {
  geometry::polygon p;
  for (const auto& [a, b] : r.points(key, 3, 10000))
    p.emplace_back(a, b);
  // Simple and counter-clockwise; edges and points numbered from 1, as a reader counts them in
  // the file (edge k runs from point k to point k + 1).
  if (const auto d = geometry::first_simplicity_defect(p)) {
    const std::size_t n = p.size();
    if (d->kind == geometry::simplicity_defect::repeated_vertex)
      r.fail(r.node_of(key), key,
             "points " + std::to_string(d->i + 1) + " and " + std::to_string((d->i + 1) % n + 1) +
                 " are the same point: an edge of zero length");
    r.fail(r.node_of(key), key,
           "edges " + std::to_string(d->i + 1) + " and " + std::to_string(d->j + 1) +
               (d->kind == geometry::simplicity_defect::crossing ? " cross" : " touch") +
               ": the polygon must be simple");
  }
  if (!(geometry::signed_area(p) > 0))
    r.fail(r.node_of(key), key,
           "must be listed counter-clockwise in (y, z) with a positive area (it has " +
               number_text(geometry::signed_area(p)) + " m^2)");
  return p;
}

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

inline void read_section(toml_table_reader& r, fdem::scene& s) {
  const int kind = r.choice("kind", 0, {"polygon", "slope"});
  if (kind == 0) {
    if (!r.has("points_m")) r.fail_table("points_m is required for kind = \"polygon\"");
    s.section = read_polygon(r, "points_m");
    s.slope.reset(); // a drawn section is no longer the Fig. 2 slope of a preset
  } else {
    slope_geometry g = s.slope ? *s.slope : slope_geometry::paper_fig2(deg(45));
    g.alpha = r.angle("alpha_deg", g.alpha, {0, 90, true, true});
    g.width = r.number("width_m", g.width, value_range::positive(), "m");
    g.slope_run = r.number("run_m", g.slope_run, value_range::positive(), "m");
    g.base = r.number("base_m", g.base, value_range::non_negative(), "m");
    if (g.slope_run > g.width)
      r.fail(r.node_of("run_m"), "run_m", "must not exceed width_m = " + number_text(g.width));
    g.length_x = s.length_x;
    s.slope = g;
    s.section = g.section();
  }
  r.finish();
}

inline void read_boundaries(toml_table_reader& r, boundary_spec& b) {
  b.bottom =
      static_cast<boundary_kind>(r.choice("bottom", static_cast<int>(b.bottom), boundary_names));
  b.back = static_cast<boundary_kind>(r.choice("back", static_cast<int>(b.back), boundary_names));
  b.front =
      static_cast<boundary_kind>(r.choice("front", static_cast<int>(b.front), boundary_names));
  b.sides =
      static_cast<boundary_kind>(r.choice("sides", static_cast<int>(b.sides), boundary_names));
  r.finish();
}

inline void read_excavation(toml_table_reader& r, excavation_spec& e) {
  e.kind = static_cast<excavation_spec::kind_type>(
      r.choice("kind", e.kind, {"none", "vertical_columns", "horizontal_layers", "polygons"}));
  e.step = r.number("step_m", e.step, value_range::positive(), "m");
  e.max_depth = r.number("max_depth_m", e.max_depth, value_range::non_negative(), "m");
  e.final_depth = r.number("final_depth_m", e.final_depth, value_range::non_negative(), "m");
  auto stages = r.tables("stages", 1, 10000);
  if (!stages.empty()) {
    e.stage_polygons.clear();
    e.stage_depths.clear();
    for (auto& st : stages) {
      if (!st.has("polygon_m")) st.fail_table("polygon_m is required in every stage");
      e.stage_depths.push_back(st.number("depth_m", static_cast<double>(e.stage_depths.size() + 1),
                                         value_range::non_negative(), "m"));
      e.stage_polygons.push_back(read_polygon(st, "polygon_m"));
      st.finish();
    }
  }
  if (e.kind == excavation_spec::polygons && e.stage_polygons.empty())
    r.fail_table("kind = \"polygons\" needs at least one [[excavation.stages]] table");
  if (e.kind != excavation_spec::polygons && !stages.empty())
    r.fail_table("[[excavation.stages]] are read only with kind = \"polygons\"");
  if (e.kind == excavation_spec::horizontal_layers && !(e.final_depth > 0))
    r.fail_table("kind = \"horizontal_layers\" needs final_depth_m > 0 (the depth whose face "
                 "position the layers are cut in front of)");
  r.finish();
}

inline void read_relax(toml_table_reader& r, relax_options& o) {
  o.tolerance = r.number("tolerance", o.tolerance, value_range::positive());
  o.kinetic_tolerance =
      r.number("kinetic_tolerance", o.kinetic_tolerance, value_range::non_negative());
  o.max_steps = static_cast<long>(r.integer("max_steps", o.max_steps, 1, 1000000000000LL));
  o.check_interval = static_cast<int>(r.integer("check_interval", o.check_interval, 1, 1000000));
  o.confirmations = static_cast<int>(r.integer("confirmations", o.confirmations, 1, 1000));
  o.failure_distance =
      r.number("failure_distance_m", o.failure_distance, value_range::non_negative(), "m");
  o.time_step = r.number("time_step_s", o.time_step, value_range::non_negative(), "s");
  o.time_step_factor =
      r.number("time_step_factor", o.time_step_factor, value_range::open_closed(0, 1));
  o.energy_windows = static_cast<int>(r.integer("energy_windows", o.energy_windows, 0, 1000));
  o.energy_window_steps =
      static_cast<long>(r.integer("energy_window_steps", o.energy_window_steps, 1, 1000000000LL));
  o.reference_force =
      r.number("reference_force_n", o.reference_force, value_range::non_negative(), "N");
  o.moving_fraction = r.number("moving_fraction", o.moving_fraction, value_range::non_negative());
  r.finish();
}

inline void read_solver(toml_table_reader& r, solver_spec& s) {
  s.law = static_cast<solver_spec::law_type>(r.choice("law", s.law, {"mohr_coulomb", "elastic"}));
  s.damping = static_cast<solver_spec::damping_type>(
      r.choice("damping", s.damping, {"local", "kinetic", "viscous", "none", "adaptive"}));
  const bool local = s.damping == solver_spec::local;
  if (s.damping == solver_spec::adaptive) {
    // Its coefficient is a ratio to critical damping, not the local alpha a preset may carry.
    s.damping_coefficient =
        r.number("damping_coefficient", 1.0, value_range::open_closed(0, 2), "(of critical)");
  } else {
    s.damping_coefficient =
        r.number("damping_coefficient", s.damping_coefficient,
                 local ? value_range::half_open(0, 1) : value_range::non_negative(),
                 local ? "(Cundall's alpha)" : "1/s");
  }
  s.lump_rule = static_cast<solver_spec::lump_type>(
      r.choice("lump_rule", s.lump_rule, {"corner", "gauss", "centre"}));
  s.density_scaling = r.boolean("density_scaling", s.density_scaling);
  read_initial_state(r, s.start);
  if (auto relax = r.table("relax")) read_relax(*relax, s.relax);
  r.finish();
}

inline void read_search(toml_table_reader& r, search_spec& s) {
  s.step = r.number("step_m", s.step, value_range::positive(), "m");
  s.resolution = r.number("resolution_m", s.resolution, value_range::positive(), "m");
  s.march = r.choice("refine", s.march ? 0 : 1, {"march", "bisect"}) == 0;
  s.march_back = static_cast<int>(r.integer("march_back", s.march_back, 0, 1000));
  if (s.resolution > s.step)
    r.fail(r.node_of("resolution_m"), "resolution_m",
           "must not exceed step_m = " + number_text(s.step));
  r.finish();
}

inline void read_reference(toml_table_reader& r, Eigen::Vector3d& p) {
  p.x() = r.number("x_m", p.x(), value_range::any(), "m");
  p.y() = r.number("y_m", p.y(), value_range::any(), "m");
  p.z() = r.number("z_m", p.z(), value_range::any(), "m");
  r.finish();
}

/// The whole document into `doc.scene`.
inline void read_scene(scene_document& doc) {
  toml_table_reader top(doc.root, "");
  fdem::scene& s = doc.scene;
  if (auto p = top.table("preset")) {
    const std::string name = p->string("name", "");
    std::string known;
    for (const auto& e : scene_presets())
      known += (known.empty() ? "" : ", ") + e.name;
    bool found = false;
    for (const auto& e : scene_presets())
      if (e.name == name) {
        s = e.make(*p);
        found = true;
        break;
      }
    if (!found) {
      const toml::node* n = p->table().get("name");
      if (!n) p->fail_table("name is required (one of: " + known + ")");
      p->fail(*n, "name", "is not a preset; known presets: " + known);
    }
    p->finish();
    doc.preset = name;
  }
  s.name = top.string("name", s.name);
  s.length_x = top.number("length_x_m", s.length_x, value_range::positive(), "m");
  if (s.slope) s.slope->length_x = s.length_x;
  s.unit_weight =
      top.scaled("unit_weight_kn_per_m3", s.unit_weight, 1e3, value_range::positive(), "kN/m^3");
  s.gravity = top.number("gravity_m_per_s2", s.gravity, value_range::positive(), "m/s^2");
  s.clip = top.boolean("clip", s.clip);
  s.min_fraction = top.number("min_fraction", s.min_fraction, value_range::half_open(0, 1));
  s.dimension = static_cast<dimension_choice>(
      top.choice("dimension", static_cast<int>(s.dimension), {"auto", "plane_strain", "3d"}));
  if (auto t = top.table("reference")) read_reference(*t, s.reference);
  if (auto t = top.table("section")) read_section(*t, s);
  if (auto t = top.table("intact_rock")) {
    s.intact_rock = read_material(*t, s.intact_rock);
    t->finish();
  }
  if (top.has("sets")) {
    auto sets = top.tables("sets", 1, 8);
    s.sets.clear();
    for (std::size_t i = 0; i < sets.size(); ++i)
      s.sets.push_back(read_joint_set(sets[i], i));
  }
  if (auto t = top.table("boundaries")) read_boundaries(*t, s.boundaries);
  if (auto t = top.table("excavation")) read_excavation(*t, s.excavation);
  if (auto t = top.table("solver")) read_solver(*t, s.solver);
  if (auto t = top.table("search")) read_search(*t, s.search);
  if (top.has("bolts")) {
    auto bolts = top.tables("bolts", 1, 1000);
    s.bolts.clear();
    for (std::size_t i = 0; i < bolts.size(); ++i)
      s.bolts.push_back(read_bolt(bolts[i], i));
  }
  for (const auto& ext : scene_extension_tables())
    if (top.has(ext)) {
      top.take(ext);
      if (!doc.root.get(ext)->is_table())
        top.fail(*doc.root.get(ext), ext, "must be a table ([" + ext + "])");
      doc.extensions.push_back(ext);
    }
  top.finish();
  if (s.sets.empty()) top.fail_table("no joint sets: give 1 to 8 [[sets]] tables, or a [preset]");
  if (s.section.size() < 3)
    top.fail_table("no section: give a [section] table (kind = \"polygon\" with points_m, or "
                   "kind = \"slope\"), or a [preset]");
}

} // namespace detail

/// Parses scene-file text; `source_name` is used in messages. Throws scene_file_error.
inline scene_document parse_scene_string(std::string_view text,
                                         const std::string& source_name = "<string>") {
  scene_document doc;
  doc.source = source_name;
  doc.root = parse_toml(text, source_name);
  detail::read_scene(doc);
  return doc;
}

/// Reads and parses a scene file. Throws scene_file_error (also when it cannot be read).
inline scene_document parse_scene_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw scene_file_error("fdem: cannot read scene file '" + path + "': " + std::strerror(errno),
                           "", 0, 0);
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene_string(text.str(), path);
}

} // namespace fdem::io
