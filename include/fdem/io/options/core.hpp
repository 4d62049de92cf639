// The scene file's own tables as scene options (fdem/io/scene_option.hpp): the preset a file
// starts from, the top-level keys, [reference], [section], [intact_rock], [[sets]],
// [boundaries], [excavation], [solver] (which chooses the compiled law and damping) and
// [search]. Their values live in fdem::scene's fields; docs/SCENES.md lists every key.
#pragma once

#include "fdem/blocks/space.hpp"
#include "fdem/damping/adaptive_damping.hpp"
#include "fdem/damping/damping_policy.hpp"
#include "fdem/geometry/polygon.hpp"
#include "fdem/io/scene_option.hpp"
#include "fdem/law/contact_law.hpp"
#include "fdem/rockmass/material.hpp"
#include "fdem/scene/excavation_plan.hpp"
#include "fdem/scene/presets.hpp"
#include "fdem/scene/resolve.hpp"
#include "fdem/scene/scene.hpp"

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace fdem::io {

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
  if (e.kind == excavation_spec::polygons && e.max_depth > 0 &&
      e.max_depth < e.stage_depths.front() - 1e-9)
    r.fail(r.node_of("max_depth_m"), "max_depth_m",
           "is shallower than the first stage's depth_m = " + number_text(e.stage_depths.front()) +
               ": no stage would run (give 0 for every stage, or a depth >= the first stage's)");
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
  s.min_failure_volume = r.number("min_failure_volume_m3", s.min_failure_volume,
                                  value_range::non_negative(), "m^3 (plane strain: m^3 per m)");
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

} // namespace detail

/// `[preset]`: the paper's scene the file starts from (scene_presets()).
struct preset_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    auto p = top.table("preset");
    if (!p) return;
    const std::string name = p->string("name", "");
    std::string known;
    for (const auto& e : scene_presets())
      known += (known.empty() ? "" : ", ") + e.name;
    bool found = false;
    for (const auto& e : scene_presets())
      if (e.name == name) {
        doc.scene = e.make(*p);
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
};

/// The top-level keys (name, length_x_m, unit_weight_kn_per_m3, gravity_m_per_s2, clip,
/// min_fraction, dimension); `dimension` chooses the compiled space.
struct top_level_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    fdem::scene& s = doc.scene;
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
  }
  static void name_combination(const fdem::scene& s, std::vector<std::string>& parts) {
    parts.emplace_back(runs_plane_strain(s) ? "plane_strain" : "3d");
  }
  template <class C, class F> static int dispatch(const fdem::scene& s, C, F&& f) {
    if (runs_plane_strain(s)) return f(typename C::template with_space<plane_strain>{});
    return f(typename C::template with_space<space_3d>{});
  }
};

/// `[reference]`: where the planes of a set with no offset pass.
struct reference_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    if (auto t = top.table("reference")) detail::read_reference(*t, doc.scene.reference);
  }
};

/// `[section]`: a drawn polygon or the Fig. 2 slope.
struct section_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    if (auto t = top.table("section")) detail::read_section(*t, doc.scene);
  }
};

/// `[intact_rock]`: the material of rock bridges and construction cuts.
struct intact_rock_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    if (auto t = top.table("intact_rock")) {
      doc.scene.intact_rock = detail::read_material(*t, doc.scene.intact_rock);
      t->finish();
    }
  }
};

/// `[[sets]]`: 1 to 8 joint sets, replacing a preset's.
struct sets_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    if (!top.has("sets")) return;
    auto sets = top.tables("sets", 1, 8);
    doc.scene.sets.clear();
    for (std::size_t i = 0; i < sets.size(); ++i)
      doc.scene.sets.push_back(detail::read_joint_set(sets[i], i));
  }
};

/// `[boundaries]`: what holds each side.
struct boundaries_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    if (auto t = top.table("boundaries")) detail::read_boundaries(*t, doc.scene.boundaries);
  }
};

/// `[excavation]` and `[[excavation.stages]]`: the plan. `fdem check` prints its stage count and
/// warns of a drawn stage whose polygon removes no block.
struct excavation_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    if (auto t = top.table("excavation")) detail::read_excavation(*t, doc.scene.excavation);
  }
  static void describe(const fdem::scene& s, const scene_facts* facts, option_report& r) {
    const auto plan = excavation_plan_of(s);
    r.row("stages", std::to_string(plan.size() + 1) + " (depth 0 and " +
                        std::to_string(plan.size()) + " excavation stages)");
    const auto& e = s.excavation;
    if (!facts || e.kind != excavation_spec::polygons) return;
    std::vector<bool> removed(facts->centroids.size(), false);
    for (std::size_t k = 0; k < plan.size(); ++k) {
      int count = 0;
      for (std::size_t b = 0; b < facts->centroids.size(); ++b)
        if (!removed[b] && plan[k].region.contains(facts->centroids[b])) {
          removed[b] = true;
          ++count;
        }
      if (count == 0)
        r.warn("excavation.stages[" + std::to_string(k + 1) +
               "] (depth_m = " + check_number(plan[k].depth) +
               ") removes no block: its polygon_m holds the centroid of no block that the "
               "earlier stages left (the stage runs, but repeats the state before it)");
    }
  }
};

/// The runner's compiled (law, damping) pairs (as LIGGGHTS lists its pair-model combinations):
/// a scene asking for another is refused with this list.
struct compiled_solver {
  solver_spec::law_type law;
  solver_spec::damping_type damping;
  const char* law_name;
  const char* damping_name;
};

inline const std::vector<compiled_solver>& compiled_solvers() {
  using s = solver_spec;
  static const std::vector<compiled_solver> list{
      {s::mohr_coulomb, s::local, "mohr_coulomb", "local"},
      {s::mohr_coulomb, s::kinetic, "mohr_coulomb", "kinetic"},
      {s::mohr_coulomb, s::viscous, "mohr_coulomb", "viscous"},
      {s::mohr_coulomb, s::adaptive, "mohr_coulomb", "adaptive"},
      {s::elastic, s::local, "elastic", "local"},
  };
  return list;
}

inline const char* lump_rule_name(solver_spec::lump_type r) {
  return r == solver_spec::corner ? "corner" : r == solver_spec::gauss ? "gauss" : "centre";
}
inline const char* damping_name(solver_spec::damping_type d) {
  const char* names[] = {"local", "kinetic", "viscous", "none", "adaptive"};
  return names[static_cast<int>(d)];
}
inline const char* law_name(solver_spec::law_type l) {
  return l == solver_spec::mohr_coulomb ? "mohr_coulomb" : "elastic";
}

/// The compiled list as text, for --help and refusals.
inline std::string compiled_solvers_text() {
  std::string out;
  for (const auto& c : compiled_solvers())
    out += std::string(out.empty() ? "" : ", ") + c.law_name + "/" + c.damping_name;
  return "{" + out + "} x {corner, gauss, centre} x {plane_strain, 3d}, double";
}

/// `[solver]` and `[solver.relax]`: the contact law, damping, lump rule and relaxation; chooses
/// the compiled law and damping (compiled_solvers()).
struct solver_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    if (auto t = top.table("solver")) detail::read_solver(*t, doc.scene.solver);
  }
  static void name_combination(const fdem::scene& s, std::vector<std::string>& parts) {
    parts.emplace_back(law_name(s.solver.law));
    parts.emplace_back(damping_name(s.solver.damping));
    parts.emplace_back(lump_rule_name(s.solver.lump_rule));
  }
  template <class C, class F> static int dispatch(const fdem::scene& s, C, F&& f) {
    using sp = solver_spec;
    auto with = [&](auto law, auto damping) {
      return f(typename C::template with_solver<decltype(law), decltype(damping)>{});
    };
    const auto law = s.solver.law;
    const auto damping = s.solver.damping;
    if (law == sp::mohr_coulomb && damping == sp::local)
      return with(mohr_coulomb_law{}, local_damping{});
    if (law == sp::mohr_coulomb && damping == sp::kinetic)
      return with(mohr_coulomb_law{}, kinetic_damping{});
    if (law == sp::mohr_coulomb && damping == sp::viscous)
      return with(mohr_coulomb_law{}, viscous_damping{});
    if (law == sp::mohr_coulomb && damping == sp::adaptive)
      return with(mohr_coulomb_law{}, adaptive_damping{});
    if (law == sp::elastic && damping == sp::local)
      return with(linear_elastic_law{}, local_damping{});
    throw invalid_parameter(
        std::string("fdem: solver law = ") + law_name(law) +
        ", damping = " + damping_name(damping) +
        " is not compiled into this runner; compiled: " + compiled_solvers_text());
  }
};

/// `[search]`: the critical-depth search.
struct search_option : scene_option_defaults {
  static void read(toml_table_reader& top, scene_document& doc) {
    if (auto t = top.table("search")) detail::read_search(*t, doc.scene.search);
  }
  static void describe(const fdem::scene& s, const scene_facts*, option_report& r) {
    r.row("search",
          "step " + check_number(s.search.step) + " m, resolution " +
              check_number(s.search.resolution) + " m, " +
              (s.search.march ? "march back " + std::to_string(s.search.march_back)
                              : std::string("bisect")) +
              (s.search.min_failure_volume > 0
                   ? ", failures of less than " + check_number(s.search.min_failure_volume) +
                         (runs_plane_strain(s) ? " m^3 per m" : " m^3") +
                         " ignored (the loose blocks taken out)"
                   : std::string()));
  }
};

} // namespace fdem::io
