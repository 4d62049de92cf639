// Scene files: what a valid file parses into (units, defaults, overrides), and the bad-input list
// of docs/SCENES.md: every case is refused with a message naming the key, the value and what is
// allowed (line and column for keys). FDEM_PRINT_SCENE_ERRORS=1 prints the table for the docs.
#include "fdem/excavation/scene_search.hpp"
#include "fdem/io/scene_file.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

using namespace fdem;

namespace {

// A small valid scene (no preset): a benched section and one joint set.
const std::string section_text = R"([section]
kind = "polygon"
points_m = [[0, 0], [40, 0], [40, 30], [20, 30], [20, 20], [10, 20], [0, 10]]
)";
const std::string set_text = R"([[sets]]
dip_deg = 65
dip_direction_deg = 270
spacing_m = 2
cohesion_mpa = 0.13
)";
const std::string base = "name = \"base\"\n" + section_text + set_text;

std::string message_of(const std::string& text) {
  try {
    io::parse_scene_string(text, "case.toml");
  } catch (const io::scene_file_error& e) {
    return e.what();
  }
  return "(accepted)";
}

struct bad_case {
  std::string what;    ///< the case, as docs/SCENES.md lists it
  std::string text;    ///< the whole file
  std::string message; ///< a part of the message it must get
};

// Each case is the valid base with one thing wrong (or a whole file), and the text its message
// must contain: the key (with its table), the value, and the allowed range or set.
std::vector<bad_case> bad_cases() {
  const std::string sets9 = [] {
    std::string s;
    for (int i = 0; i < 9; ++i)
      s += set_text;
    return s;
  }();
  return {
      {"typo in a top-level key", "lenght_x_m = 50\n" + base,
       "case.toml:1:1: unknown key 'lenght_x_m' at the top level (did you mean 'length_x_m'?)"},
      {"typo in a set's key", base + "spacng_m = 2\n",
       "case.toml:10:1: unknown key 'spacng_m' in [sets[1]] (did you mean 'spacing_m'?)"},
      {"unknown table", base + "[solver.relaxx]\ntolerance = 1e-5\n",
       "unknown key 'relaxx' in [solver] (did you mean 'relax'?)"},
      {"key unknown anywhere", base + "[boundaries]\nleft = \"fixed\"\n",
       "unknown key 'left' in [boundaries] (see docs/SCENES.md)"},
      {"number given as a string", base + "tensile_mpa = \"0.6\"\n",
       "sets[1].tensile_mpa = \"0.6\" is invalid: must be a number, not a string"},
      {"dip out of range",
       "name = \"x\"\n" + section_text + "[[sets]]\ndip_deg = 95\ndip_direction_deg = 0\n",
       "case.toml:6:11: sets[1].dip_deg = 95 is invalid: must be in [0, 90] deg"},
      {"dip direction 360",
       "name = \"x\"\n" + section_text + "[[sets]]\ndip_deg = 45\ndip_direction_deg = 360\n",
       "sets[1].dip_direction_deg = 360 is invalid: must be in [0, 360) deg"},
      {"missing dip direction", "name = \"x\"\n" + section_text + "[[sets]]\ndip_deg = 45\n",
       "[sets[1]]: dip_direction_deg is required"},
      {"negative spacing", base + "[[sets]]\ndip_deg = 0\ndip_direction_deg = 0\nspacing_m = -2\n",
       "sets[2].spacing_m = -2 is invalid: must be > 0 m"},
      {"spacing nan", base + "[[sets]]\ndip_deg = 0\ndip_direction_deg = 0\nspacing_m = nan\n",
       "sets[2].spacing_m = nan is invalid: must be > 0 m"},
      {"length inf", "length_x_m = inf\n" + base, "length_x_m = inf is invalid: must be > 0 m"},
      {"friction 90 deg", base + "[intact_rock]\nfriction_deg = 90\n",
       "intact_rock.friction_deg = 90 is invalid: must be in [0, 90) deg"},
      {"negative cohesion",
       "name = \"x\"\n" + section_text +
           "[[sets]]\ndip_deg = 45\ndip_direction_deg = 0\ncohesion_mpa = -0.1\n",
       "sets[1].cohesion_mpa = -0.1 is invalid: must be >= 0 MPa"},
      {"zero stiffness", base + "[intact_rock]\nnormal_stiffness_gpa_per_m = 0\n",
       "intact_rock.normal_stiffness_gpa_per_m = 0 is invalid: must be > 0 GPa/m"},
      {"nine joint sets", "name = \"x\"\n" + section_text + sets9,
       "sets = [ 9 tables ] is invalid: must have 1 to 8 entries, not 9"},
      {"no joint sets", "name = \"x\"\n" + section_text,
       "the scene: no joint sets: give 1 to 8 [[sets]] tables, or a [preset]"},
      {"no section", "name = \"x\"\n" + set_text, "the scene: no section"},
      {"section of two points", "[section]\npoints_m = [[0, 0], [1, 0]]\n" + set_text,
       "section.points_m = [ [ 0, 0 ], [ 1, 0 ] ] is invalid: must have 3 to 10000 entries, not 2"},
      {"clockwise section", "[section]\npoints_m = [[0, 0], [0, 10], [10, 0]]\n" + set_text,
       "must be listed counter-clockwise in (y, z) with a positive area (it has -50"},
      {"self-intersecting section",
       "[section]\npoints_m = [[0, 0], [10, 10], [10, 0], [0, 10]]\n" + set_text,
       "edges 1 and 3 cross: the polygon must be simple"},
      {"section touching itself",
       "[section]\npoints_m = [[0, 0], [10, 0], [10, 10], [5, 10], [10, 5]]\n" + set_text,
       "edges 2 and 4 touch: the polygon must be simple"},
      {"repeated section point",
       "[section]\npoints_m = [[0, 0], [10, 0], [10, 0], [0, 10]]\n" + set_text,
       "points 2 and 3 are the same point: an edge of zero length"},
      {"point with three numbers",
       "[section]\npoints_m = [[0, 0], [10, 0, 1], [0, 10]]\n" + set_text,
       "section.points_m[2] = [ 10, 0, 1 ] is invalid: must be a pair of numbers [y, z] in metres"},
      {"unknown section kind", "[section]\nkind = \"circle\"\n" + set_text,
       "section.kind = \"circle\" is invalid: must be one of \"polygon\", \"slope\""},
      {"unknown preset", "[preset]\nname = \"table9\"\n",
       "preset.name = \"table9\" is invalid: is not a preset; known presets:"},
      {"unknown damping", base + "[solver]\ndamping = \"cundall\"\n",
       "solver.damping = \"cundall\" is invalid: must be one of \"local\", \"kinetic\", "
       "\"viscous\", \"none\", \"adaptive\""},
      {"adaptive damping ratio 3",
       base + "[solver]\ndamping = \"adaptive\"\ndamping_coefficient = 3\n",
       "solver.damping_coefficient = 3 is invalid: must be in (0, 2] (of critical)"},
      {"local damping alpha 1", base + "[solver]\ndamping_coefficient = 1\n",
       "solver.damping_coefficient = 1 is invalid: must be in [0, 1) (Cundall's alpha)"},
      {"unknown boundary", base + "[boundaries]\nbottom = \"pinned\"\n",
       "boundaries.bottom = \"pinned\" is invalid: must be one of \"free\", \"fixed\", \"roller\""},
      {"persistence 0", base + "[sets.persistence]\nfraction = 0\n",
       "sets[1].persistence.fraction = 0 is invalid: must be in (0, 1]"},
      {"persistence 1.5", base + "[sets.persistence]\nfraction = 1.5\n",
       "sets[1].persistence.fraction = 1.5 is invalid: must be in (0, 1]"},
      {"negative seed", base + "[sets.persistence]\nlayout = \"random\"\nseed = -1\n",
       "sets[1].persistence.seed = -1 is invalid: must be an integer in [0, "},
      {"polygon excavation without stages", base + "[excavation]\nkind = \"polygons\"\n",
       "[excavation]: kind = \"polygons\" needs at least one [[excavation.stages]] table"},
      {"stages without polygons kind",
       base + "[excavation]\nkind = \"vertical_columns\"\n[[excavation.stages]]\npolygon_m = "
              "[[0, 0], [1, 0], [0, 1]]\n",
       "[[excavation.stages]] are read only with kind = \"polygons\""},
      {"layers without final depth", base + "[excavation]\nkind = \"horizontal_layers\"\n",
       "kind = \"horizontal_layers\" needs final_depth_m > 0"},
      {"resolution over step", base + "[search]\nstep_m = 1\nresolution_m = 2\n",
       "search.resolution_m = 2 is invalid: must not exceed step_m = 1"},
      {"zero step budget", base + "[solver.relax]\nmax_steps = 0\n",
       "solver.relax.max_steps = 0 is invalid: must be an integer in [1, 1000000000000]"},
      {"fractional step budget", base + "[solver.relax]\nmax_steps = 1.5\n",
       "solver.relax.max_steps = 1.5 is invalid: must be an integer, not a number"},
      {"time-step factor over 1", base + "[solver.relax]\ntime_step_factor = 1.5\n",
       "solver.relax.time_step_factor = 1.5 is invalid: must be in (0, 1]"},
      {"boolean as a string", "clip = \"yes\"\n" + base,
       "clip = \"yes\" is invalid: must be true or false, not a string"},
      {"unknown dimension", "dimension = \"2d\"\n" + base,
       "dimension = \"2d\" is invalid: must be one of \"auto\", \"plane_strain\", \"3d\""},
      {"sets as one table", "name = \"x\"\n" + section_text + "[sets]\ndip_deg = 45\n",
       "sets = { table } is invalid: must be an array, not a table"},
      {"slope run over width", "[section]\nkind = \"slope\"\nwidth_m = 40\nrun_m = 50\n" + set_text,
       "section.run_m = 50 is invalid: must not exceed width_m = 40"},
      {"extension table not a table", "fos = 3\n" + base,
       "fos = 3 is invalid: must be a table ([fos])"},
      {"TOML syntax error", base + "spacing_m 2\n", "TOML syntax error"},
      {"duplicate key", base + "spacing_m = 3\n", "case.toml:10:"},
      {"max depth shallower than every polygon stage",
       base + "[excavation]\nkind = \"polygons\"\nmax_depth_m = 0.5\n[[excavation.stages]]\n"
              "polygon_m = [[-1, 10], [5, 10], [5, 40], [-1, 40]]\ndepth_m = 2\n",
       "case.toml:12:15: excavation.max_depth_m = 0.5 is invalid: is shallower than the first "
       "stage's depth_m = 2: no stage would run"},
      {"water surface not single-valued", base + "[water]\npoints_m = [[0, 5], [20, 8], [10, 9]]\n",
       "case.toml:11:30: water.points_m[3] = [ 10, 9 ] is invalid: y must increase from point to "
       "point (the surface must be single-valued: one z_w above each y)"},
      {"water surface leaving the section", base + "[water]\npoints_m = [[-5, 5], [40, 8]]\n",
       "case.toml:11:13: water.points_m[1] = [ -5, 5 ] is invalid: leaves the section: y must be "
       "within the section's [0, 40] m"},
      {"water without a surface", base + "[water]\ngamma_w_kn_per_m3 = 10\n",
       "case.toml:10:1: [water]: give exactly one of level_m (a horizontal water level, m) and "
       "points_m"},
      {"gamma_w zero", base + "[water]\nlevel_m = 10\ngamma_w_kn_per_m3 = 0\n",
       "case.toml:12:21: water.gamma_w_kn_per_m3 = 0 is invalid: must be > 0 kN/m^3"},
      {"kh of 1", base + "[seismic]\nkh = 1\n",
       "case.toml:11:6: seismic.kh = 1 is invalid: must be in [0, 1)"},
      {"negative kh", base + "[seismic]\nkh = -0.1\n",
       "case.toml:11:6: seismic.kh = -0.1 is invalid: must be in [0, 1)"},
      {"kv nan", base + "[seismic]\nkv = nan\n",
       "case.toml:11:6: seismic.kv = nan is invalid: must be in [0, 1)"},
      {"load off the ground surface",
       base + "[[loads]]\nkind = \"line\"\ny_m = 50\nforce_kn_per_m = 100\n",
       "case.toml:12:7: loads[1].y_m = 50 is invalid: is off the ground surface: must be within "
       "the section's y range [0, 40] m"},
      {"load of zero extent",
       base + "[[loads]]\nkind = \"pressure\"\ny0_m = 25\ny1_m = 25\npressure_kpa = 50\n",
       "case.toml:13:8: loads[1].y1_m = 25 is invalid: must exceed y0_m = 25 (a pressure of zero "
       "extent)"},
      {"load of zero force", base + "[[loads]]\nkind = \"line\"\ny_m = 25\nforce_kn_per_m = 0\n",
       "case.toml:13:18: loads[1].force_kn_per_m = 0 is invalid: must be > 0 kN/m"},
      {"negative least failure volume", base + "[search]\nmin_failure_volume_m3 = -1\n",
       "case.toml:11:25: search.min_failure_volume_m3 = -1 is invalid: must be >= 0 m^3 (plane "
       "strain: m^3 per m)"},
  };
}

} // namespace

TEST_CASE("a scene file parses into the scene with SI units", "[scene_file]") {
  const auto doc =
      io::parse_scene_string("length_x_m = 30\nunit_weight_kn_per_m3 = 25\n" + base + R"([[sets]]
name = "bedding"
dip_deg = 10
dip_direction_deg = 90
offset_m = 1.5
material = "intact"
tensile_mpa = 0.2
[sets.persistence]
fraction = 0.6
trace_length_m = 4
[solver]
damping = "kinetic"
lump_rule = "gauss"
[solver.relax]
max_steps = 5000
[search]
step_m = 4
refine = "bisect"
[fos]
anything = 1
)");
  const auto& s = doc.scene;
  CHECK(s.name == "base");
  REQUIRE(s.section.size() == 7);
  CHECK(s.section[3].x() == 20.0);
  CHECK(s.length_x == 30.0);
  CHECK(s.unit_weight == 25e3);
  REQUIRE(s.sets.size() == 2);
  // Degrees convert exactly as fdem::deg does (bitwise: presets compare equal).
  CHECK(s.sets[0].dip == deg(65));
  CHECK(s.sets[0].dip_direction == deg(270));
  CHECK(s.sets[0].material.cohesion == 0.13 * 1e6);
  CHECK(s.sets[0].material.friction_angle == paper_joint().friction_angle); // default kept
  CHECK(std::isnan(s.sets[0].offset));
  CHECK(s.sets[1].name == "bedding");
  CHECK(s.sets[1].offset == 1.5);
  CHECK(s.sets[1].material.normal_stiffness == paper_intact_rock().normal_stiffness);
  CHECK(s.sets[1].material.tensile_strength == 0.2e6);
  CHECK(s.sets[1].persistence.fraction == 0.6);
  CHECK(s.sets[1].persistence.trace_length == 4.0);
  CHECK(s.solver.damping == solver_spec::kinetic);
  CHECK(s.solver.lump_rule == solver_spec::gauss);
  CHECK(s.solver.relax.max_steps == 5000);
  CHECK(s.solver.relax.energy_window_steps == 1000); // scene default kept
  CHECK(s.search.step == 4.0);
  CHECK_FALSE(s.search.march);
  CHECK_FALSE(s.slope.has_value());
  REQUIRE(doc.extensions == std::vector<std::string>{"fos"});
}

TEST_CASE("a scene file's absent keys keep the scene defaults", "[scene_file]") {
  const auto s = io::parse_scene_string(base).scene;
  const fdem::scene d;
  CHECK(s.length_x == d.length_x);
  CHECK(s.unit_weight == d.unit_weight);
  CHECK(s.gravity == d.gravity);
  CHECK(s.clip == d.clip);
  CHECK(s.dimension == d.dimension);
  CHECK(s.boundaries.bottom == d.boundaries.bottom);
  CHECK(s.excavation.kind == d.excavation.kind);
  CHECK(s.solver.relax.tolerance == d.solver.relax.tolerance);
  CHECK(s.sets[0].spacing == 2.0);
  CHECK(s.sets[0].persistence.persistent());
}

TEST_CASE("a slope section from Fig. 2 parameters", "[scene_file]") {
  const auto s = io::parse_scene_string("length_x_m = 40\n[section]\nkind = \"slope\"\nalpha_deg = "
                                        "45\n" +
                                        set_text)
                     .scene;
  REQUIRE(s.slope.has_value());
  const auto g = slope_geometry::paper_fig2(deg(45));
  CHECK(s.slope->alpha == g.alpha);
  CHECK(s.slope->length_x == 40.0);
  CHECK(s.section == g.section());
}

TEST_CASE("an extension table's reader reports its unknown keys with line and column",
          "[scene_file]") {
  const auto doc =
      io::parse_scene_string(base + "[fos]\ntolerance = 0.01\ntolerence = 2\n", "f.toml");
  auto r = doc.extension("fos");
  CHECK(r.number("tolerance", 0.05, io::value_range::positive()) == 0.01);
  try {
    r.finish();
    FAIL("finish() accepted an unknown key");
  } catch (const io::scene_file_error& e) {
    CHECK(std::string(e.what()) ==
          "f.toml:12:1: unknown key 'tolerence' in [fos] (did you mean 'tolerance'?)");
    CHECK(e.line() == 12);
    CHECK(e.column() == 1);
    CHECK(e.key() == "fos.tolerence");
  }
  // Absent extension: every getter's default, and nothing unknown.
  auto none = doc.extension("tilt");
  CHECK(none.number("step_deg", 0.5) == 0.5);
  none.finish();
}

TEST_CASE("a missing scene file is refused with its path", "[scene_file]") {
  CHECK_THROWS_WITH(io::parse_scene_file("/nonexistent/x.toml"),
                    Catch::Contains("cannot read scene file '/nonexistent/x.toml'"));
}

TEST_CASE("every bad scene file gets its message", "[scene_file]") {
  const bool print = std::getenv("FDEM_PRINT_SCENE_ERRORS") != nullptr;
  int n = 0;
  for (const auto& c : bad_cases()) {

    ++n;
    const std::string m = message_of(c.text);
    INFO("case: " << c.what << "\nmessage: " << m);
    CHECK(m.find(c.message) != std::string::npos);
    CHECK(m != "(accepted)");
    if (print) std::cout << "| " << c.what << " | `" << m << "` |\n";
  }
  CHECK(n >= 25);
}

// ---- shipped scenes against the C++ presets -----------------------------------------------------

namespace {

std::string scene_path(const std::string& name) {
  return std::string(FDEM_SOURCE_DIR) + "/examples/scenes/" + name;
}

bool same_material(const joint_material& a, const joint_material& b) {
  return a.normal_stiffness == b.normal_stiffness && a.shear_stiffness == b.shear_stiffness &&
         a.friction_angle == b.friction_angle && a.cohesion == b.cohesion &&
         a.tensile_strength == b.tensile_strength && a.name == b.name;
}

bool same_number(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// Every field the build and the search read, compared bitwise (NaN equal to NaN).
void require_same_scene(const fdem::scene& a, const fdem::scene& b) {
  CHECK(a.name == b.name);
  REQUIRE(a.section.size() == b.section.size());
  for (std::size_t i = 0; i < a.section.size(); ++i)
    CHECK((a.section[i].x() == b.section[i].x() && a.section[i].y() == b.section[i].y()));
  CHECK(a.length_x == b.length_x);
  REQUIRE(a.sets.size() == b.sets.size());
  for (std::size_t k = 0; k < a.sets.size(); ++k) {
    INFO("set " << k);
    const auto &x = a.sets[k], &y = b.sets[k];
    CHECK(x.name == y.name);
    CHECK(x.dip == y.dip);
    CHECK(x.dip_direction == y.dip_direction);
    CHECK(x.spacing == y.spacing);
    CHECK(same_number(x.offset, y.offset));
    CHECK(same_material(x.material, y.material));
    CHECK(x.persistence.fraction == y.persistence.fraction);
    CHECK(x.persistence.trace_length == y.persistence.trace_length);
    CHECK(x.persistence.layout == y.persistence.layout);
    CHECK(x.persistence.stagger == y.persistence.stagger);
    CHECK(x.persistence.seed == y.persistence.seed);
  }
  CHECK(same_material(a.intact_rock, b.intact_rock));
  for (int i = 0; i < 3; ++i)
    CHECK(same_number(a.reference[i], b.reference[i]));
  CHECK(a.unit_weight == b.unit_weight);
  CHECK(a.gravity == b.gravity);
  CHECK(a.clip == b.clip);
  CHECK(a.min_fraction == b.min_fraction);
  CHECK(a.dimension == b.dimension);
  CHECK(a.boundaries.bottom == b.boundaries.bottom);
  CHECK(a.boundaries.back == b.boundaries.back);
  CHECK(a.boundaries.front == b.boundaries.front);
  CHECK(a.boundaries.sides == b.boundaries.sides);
  CHECK(a.excavation.kind == b.excavation.kind);
  CHECK(a.excavation.step == b.excavation.step);
  CHECK(a.excavation.max_depth == b.excavation.max_depth);
  CHECK(a.excavation.final_depth == b.excavation.final_depth);
  CHECK(a.excavation.stage_depths == b.excavation.stage_depths);
  CHECK(a.solver.law == b.solver.law);
  CHECK(a.solver.damping == b.solver.damping);
  CHECK(a.solver.damping_coefficient == b.solver.damping_coefficient);
  CHECK(a.solver.lump_rule == b.solver.lump_rule);
  CHECK(a.solver.density_scaling == b.solver.density_scaling);
  CHECK(a.solver.relax.tolerance == b.solver.relax.tolerance);
  CHECK(a.solver.relax.max_steps == b.solver.relax.max_steps);
  CHECK(a.solver.relax.energy_window_steps == b.solver.relax.energy_window_steps);
  CHECK(a.solver.relax.time_step == b.solver.relax.time_step);
  CHECK(a.search.step == b.search.step);
  CHECK(a.search.resolution == b.search.resolution);
  CHECK(a.search.march == b.search.march);
  CHECK(a.search.march_back == b.search.march_back);
  REQUIRE(a.slope.has_value() == b.slope.has_value());
  if (a.slope) {
    CHECK(a.slope->alpha == b.slope->alpha);
    CHECK(a.slope->width == b.slope->width);
    CHECK(a.slope->slope_run == b.slope->slope_run);
    CHECK(a.slope->base == b.slope->base);
    CHECK(a.slope->length_x == b.slope->length_x);
  }
}

} // namespace

TEST_CASE("the shipped scene files are the C++ presets, value for value", "[scene_file]") {
  SECTION("sect41") {
    require_same_scene(io::parse_scene_file(scene_path("sect41.toml")).scene, presets::sect41());
  }
  SECTION("table1 theta 65") {
    require_same_scene(io::parse_scene_file(scene_path("table1_theta65.toml")).scene,
                       presets::table1(65));
  }
  SECTION("benched, four sets") {
    require_same_scene(io::parse_scene_file(scene_path("benched_four_sets.toml")).scene,
                       presets::benched_four_sets());
  }
  SECTION("3D wedge") {
    require_same_scene(io::parse_scene_file(scene_path("wedge_3d.toml")).scene,
                       presets::wedge_3d());
  }
}

// The file's model is the preset's, bit for bit: blocks, contacts, lump points, and the state
// after 200 steps (so `fdem critical-depth` on the file runs the very model `table1 --theta 65`
// runs: the same Ds, 47 m).
TEST_CASE("table1_theta65.toml builds the table1 preset's model bit for bit", "[scene_file]") {
  auto a =
      prepare_scene<plane_strain>(io::parse_scene_file(scene_path("table1_theta65.toml")).scene);
  auto b = prepare_scene<plane_strain>(presets::table1(65));
  auto &ma = a.sm.model, &mb = b.sm.model;
  REQUIRE(ma.num_blocks() == mb.num_blocks());
  REQUIRE(ma.num_contacts() == mb.num_contacts());
  REQUIRE(a.relax.time_step == b.relax.time_step);
  int differing = 0;
  for (int i = 0; i < ma.num_blocks(); ++i)
    if (ma.centroid(i) != mb.centroid(i) || ma.real_mass(i) != mb.real_mass(i) ||
        ma.fixed_dofs(i) != mb.fixed_dofs(i))
      ++differing;
  for (int c = 0; c < ma.num_contacts(); ++c)
    for (int k = 0; k < plane_strain::points; ++k)
      if (ma.point_position(c, k) != mb.point_position(c, k) ||
          ma.point_area(c, k) != mb.point_area(c, k) ||
          ma.contact_material(c) != mb.contact_material(c))
        ++differing;
  auto sa = scene_stepper(a.sm.scene), sb = scene_stepper(b.sm.scene);
  sa.do_steps(ma, a.relax.time_step, 200);
  sb.do_steps(mb, b.relax.time_step, 200);
  for (int i = 0; i < ma.num_blocks(); ++i)
    if (ma.displacement(i) != mb.displacement(i) || ma.rotation(i) != mb.rotation(i)) ++differing;
  CHECK(differing == 0);
}

TEST_CASE("a preset's keys are checked and a file overrides the preset", "[scene_file]") {
  const auto s =
      io::parse_scene_string("[preset]\nname = \"table1\"\ntheta_deg = 70\n[solver]\ndamping = "
                             "\"kinetic\"\n")
          .scene;
  CHECK(s.sets[0].dip == deg(70));
  CHECK(s.solver.damping == solver_spec::kinetic);
  // Adaptive damping's coefficient is a ratio to critical: 1 unless given, never the preset's
  // local alpha (0.8).
  const auto a = io::parse_scene_string("[preset]\nname = \"table1\"\ntheta_deg = 65\n[solver]\n"
                                        "damping = \"adaptive\"\n")
                     .scene;
  CHECK(a.solver.damping == solver_spec::adaptive);
  CHECK(a.solver.damping_coefficient == 1.0);
  CHECK(io::parse_scene_string("[preset]\nname = \"table1\"\ntheta_deg = 65\n[solver]\n"
                               "damping = \"adaptive\"\ndamping_coefficient = 0.7\n")
            .scene.solver.damping_coefficient == 0.7);
  CHECK_THROWS_WITH(io::parse_scene_string("[preset]\nname = \"table1\"\n", "p.toml"),
                    "p.toml:1:1: [preset]: theta_deg is required for preset \"table1\"");
  CHECK_THROWS_WITH(
      io::parse_scene_string("[preset]\nname = \"table1\"\ntheta_deg = 40\n", "p.toml"),
      "p.toml:3:13: preset.theta_deg = 40 is invalid: must be in (45, 90) deg");
  CHECK_THROWS_WITH(
      io::parse_scene_string("[preset]\nname = \"fig13\"\ntheta_deg = 60\ntheta_dg = 1\n",
                             "p.toml"),
      Catch::Contains("unknown key 'theta_dg' in [preset] (did you mean 'theta_deg'?)"));
}

// ---- scene options: one type each, registered once
// -----------------------------------------------

namespace {

/// An option of this test only: reads [probe] (a number), validates it, describes it and chooses
/// nothing, to show that an option needs no edit anywhere but its type and a list.
struct probe_option : io::scene_option_defaults {
  static void read(io::toml_table_reader& top, io::scene_document& doc) {
    if (auto t = top.table("probe")) {
      doc.scene.options.set("probe", t->number("level_m", 0.0, io::value_range::any(), "m"));
      t->finish();
    }
  }
  static void validate(const fdem::scene& s) {
    if (const double* v = s.options.find<double>("probe"))
      detail::require(*v >= 0, "scene.probe.level [m]", *v, "must be >= 0");
  }
  static void describe(const fdem::scene& s, const io::scene_facts*, io::option_report& r) {
    if (const double* v = s.options.find<double>("probe"))
      r.row("probe", "level " + io::check_number(*v) + " m");
  }
  static void name_combination(const fdem::scene& s, std::vector<std::string>& parts) {
    if (s.options.has("probe")) parts.emplace_back("probe");
  }
};

using probe_list = io::option_list<io::top_level_option, io::section_option, io::sets_option,
                                   io::solver_option, probe_option>;

} // namespace

TEST_CASE("a scene option reads, validates, describes, names and dispatches itself",
          "[scene_file][options]") {
  toml::table root = io::parse_toml(base + "[probe]\nlevel_m = 2.5\n", "case.toml");
  io::scene_document doc;
  doc.root = root;
  io::toml_table_reader top(doc.root, "");
  io::for_each_option(probe_list{}, [&](auto option) { decltype(option)::read(top, doc); });
  top.finish(); // every key taken: [probe] was read by its option
  REQUIRE(doc.scene.options.find<double>("probe"));
  CHECK(*doc.scene.options.find<double>("probe") == 2.5);
  CHECK_NOTHROW(io::validate_options(probe_list{}, doc.scene));
  const auto r = io::describe_options(probe_list{}, doc.scene, nullptr);
  REQUIRE(r.rows.size() == 1);
  CHECK(r.rows[0].second == "level 2.5 m");
  CHECK(io::combination_of(probe_list{}, doc.scene) ==
        "plane_strain / mohr_coulomb / local / corner / probe / double");
  doc.scene.options.set("probe", -1.0);
  CHECK_THROWS_WITH(io::validate_options(probe_list{}, doc.scene),
                    Catch::Contains("scene.probe.level [m]"));
  // The stock list reads the same file but refuses [probe]: an option not registered is unknown.
  CHECK_THROWS_WITH(io::parse_scene_string(base + "[probe]\nlevel_m = 2.5\n", "case.toml"),
                    Catch::Contains("unknown key 'probe' at the top level"));
}

TEST_CASE("the options' dispatch chooses the compiled space, law and damping",
          "[scene_file][options]") {
  auto chosen = [](const std::string& text) {
    const auto doc = io::parse_scene_string(text, "case.toml");
    return io::dispatch_options(
        io::scene_options{}, doc.scene, io::compiled_types<>{}, [](auto types) {
          using C = decltype(types);
          return (std::is_same_v<typename C::space, plane_strain> ? 1 : 0) +
                 (std::is_same_v<typename C::law, mohr_coulomb_law> ? 2 : 0) +
                 (std::is_same_v<typename C::damping, kinetic_damping> ? 4 : 0);
        });
  };
  CHECK(chosen(base) == 3);
  CHECK(chosen(base + "[solver]\ndamping = \"kinetic\"\n") == 7);
  CHECK(chosen(base + "[solver]\nlaw = \"elastic\"\n") == 1);
  CHECK(chosen("dimension = \"3d\"\n" + base) == 2);
  CHECK_THROWS_WITH(chosen(base + "[solver]\ndamping = \"none\"\n"),
                    Catch::Contains("damping = none is not compiled into this runner"));
}

TEST_CASE("a polygon stage that removes no block is named by the check; max_depth_m is honoured",
          "[scene_file][options]") {
  // Stage 2 repeats stage 1's polygon, stage 3 lies outside the section: neither removes a block.
  const std::string stages = R"([excavation]
kind = "polygons"
[[excavation.stages]]
polygon_m = [[-1, 10], [10, 10], [10, 40], [-1, 40]]
depth_m = 2
[[excavation.stages]]
polygon_m = [[-1, 10], [10, 10], [10, 40], [-1, 40]]
depth_m = 4
[[excavation.stages]]
polygon_m = [[50, 0], [60, 0], [60, 10], [50, 10]]
depth_m = 6
[[excavation.stages]]
polygon_m = [[5, 5], [41, 5], [41, 40], [5, 40]]
depth_m = 8
)";
  const auto doc = io::parse_scene_string(base + stages, "case.toml");
  auto p = prepare_scene<plane_strain>(doc.scene);
  io::scene_facts facts;
  facts.centroids = p.sm.section_centroid;
  const auto r = io::describe_options(io::scene_options{}, doc.scene, &facts);
  REQUIRE(r.rows.size() == 2);
  CHECK(r.rows[0].first == "stages");
  CHECK(r.rows[0].second == "5 (depth 0 and 4 excavation stages)");
  REQUIRE(r.warnings.size() == 2);
  CHECK_THAT(r.warnings[0],
             Catch::StartsWith("excavation.stages[2] (depth_m = 4) removes no block"));
  CHECK_THAT(r.warnings[1],
             Catch::StartsWith("excavation.stages[3] (depth_m = 6) removes no block"));
  // Without a model the check cannot tell, and says nothing.
  CHECK(io::describe_options(io::scene_options{}, doc.scene, nullptr).warnings.empty());

  // max_depth_m keeps the stages not deeper than it (it was read and ignored before).
  const auto capped =
      io::parse_scene_string(base + stages.substr(0, stages.find("[[")) + "max_depth_m = 5\n" +
                                 stages.substr(stages.find("[[")),
                             "case.toml");
  const auto plan = excavation_plan_of(capped.scene);
  REQUIRE(plan.size() == 2);
  CHECK(plan[1].depth == 4.0);
  CHECK(excavation_max_depth(capped.scene) == 4.0);
  CHECK(excavation_plan_of(doc.scene).size() == 4);
}

// ---- what failed
// ---------------------------------------------------------------------------------

TEST_CASE("a failed stage names its mechanism; loose blocks below the least volume are taken out",
          "[scene_file][mechanism]") {
  // tests/scenes/small_slope.toml: stable at 2 m, at 4 m three blocks at the face slide on set 1.
  const auto doc =
      io::parse_scene_file(std::string(FDEM_SOURCE_DIR) + "/tests/scenes/small_slope.toml");
  auto run = [](const fdem::scene& s) {
    auto p = prepare_scene<plane_strain>(s);
    auto st = scene_stepper(s);
    std::vector<double> measures;
    const auto history = run_stages(p, st, no_stage_observer{}, true);
    for (int b = 0; b < p.sm.model.num_blocks(); ++b)
      measures.push_back(p.sm.model.measure(b));
    return std::make_pair(history, measures);
  };
  const auto [history, measures] = run(doc.scene);
  REQUIRE(history.size() == 3);
  for (std::size_t k = 0; k < 2; ++k) {
    CHECK(history[k].relax.verdict == verdict::stable);
    CHECK(history[k].mechanism.empty()); // a stable stage has none
  }
  const auto& failed = history[2];
  REQUIRE(failed.relax.verdict == verdict::failed);
  const auto& m = failed.mechanism;
  REQUIRE(m.blocks.size() == failed.relax.moving_blocks.size());
  REQUIRE_FALSE(m.blocks.empty());
  double sum = 0;
  for (const auto& b : m.blocks) {
    CHECK(b.measure == measures[static_cast<std::size_t>(b.block)]);
    CHECK(std::isnan(b.centroid.x())); // plane strain: no x
    CHECK(b.centroid.y() >= m.lo.y());
    CHECK(b.centroid.y() <= m.hi.y());
    sum += b.measure;
  }
  CHECK(m.measure == Approx(sum).epsilon(1e-12)); // the same sum, in another order at most
  CHECK(m.centroid.y() >= m.lo.y());
  CHECK(m.centroid.y() <= m.hi.y());
  int slips = 0;
  for (const auto& e : m.slips)
    slips += e.points;
  CHECK(slips == m.slipping_points);
  CHECK(m.slipping_points == static_cast<int>(failed.relax.slipping_points.size()));
  REQUIRE(m.slips.size() == 1);
  CHECK(m.slips[0].material == 0); // on set 1, the 65 deg joints

  // With a least volume above the three blocks' they are taken out and the stage stands; the
  // search goes on to 6 m, where a larger mass fails.
  fdem::scene loose = doc.scene;
  loose.search.min_failure_volume = 1.2 * m.measure;
  const auto [h2, unused] = run(loose);
  (void)unused;
  REQUIRE(h2.size() >= 3);
  CHECK(h2[0].relax.steps == history[0].relax.steps); // the stages before are untouched
  CHECK(h2[1].relax.steps == history[1].relax.steps);
  CHECK(h2[2].relax.verdict == verdict::stable);
  REQUIRE(h2[2].ignored.blocks.size() == m.blocks.size());
  CHECK(h2[2].ignored.measure == Approx(m.measure).epsilon(1e-12));
  CHECK(h2[2].ignored.measure < loose.search.min_failure_volume);
  REQUIRE(h2.size() == 4);
  CHECK(h2[3].relax.verdict == verdict::failed);
  CHECK(h2[3].mechanism.measure >= loose.search.min_failure_volume);
  CHECK(h2[3].ignored.blocks.empty());
}

// ---- effects: [water], [seismic], [[loads]]
// -------------------------------------------------------

TEST_CASE("the effect tables parse into fdem's effects and act in every stage",
          "[scene_file][effects]") {
  const auto doc =
      io::parse_scene_file(std::string(FDEM_SOURCE_DIR) + "/tests/scenes/small_slope_effects.toml");
  const auto& s = doc.scene;
  REQUIRE(scene_water(s));
  CHECK(scene_water(s)->tables.front().is_level());
  CHECK(scene_water(s)->tables.front().at(0, 3) == 6.0);
  CHECK(scene_water(s)->unit_weight == 9.81e3);
  REQUIRE(scene_seismic(s));
  CHECK(scene_seismic(s)->kh == 0.1);
  CHECK(scene_seismic(s)->kv == 0.0);
  REQUIRE(scene_loads(s));
  REQUIRE(scene_loads(s)->size() == 2);
  CHECK((*scene_loads(s))[0].lines.at(0).force == 20e3);
  CHECK((*scene_loads(s))[1].pressures.at(0).pressure == 15e3);
  CHECK(io::combination_of(io::scene_options{}, s) ==
        "plane_strain / mohr_coulomb / local / corner / joint_water / pseudo_static / surcharge "
        "/ double");

  // Stage 0 under all three: pore pressures at the lump points below z_w = 6 m, loads on blocks;
  // every load finds blocks (the check's report says so) and all of it is placed.
  auto p = prepare_scene<plane_strain>(s);
  const auto report = scene_effect_report(p.sm.model, s);
  REQUIRE(report.notes.size() == 4); // the water, the earthquake, the two loads
  for (const auto& n : report.notes) {
    INFO(n.effect << ": " << n.what);
    CHECK(n.touched());
    CHECK(n.complete());
  }
  auto st = scene_stepper(s);
  run_stages(p, st, no_stage_observer{}, true, 0);
  CHECK(p.sm.model.has_pore_pressures());
  CHECK(p.sm.model.has_external_loads());

  // A dry scene is never given loads: it runs the code it ran before the effects.
  fdem::scene dry = s;
  dry.options = {};
  auto q = prepare_scene<plane_strain>(dry);
  auto st2 = scene_stepper(dry);
  run_stages(q, st2, no_stage_observer{}, true, 0);
  CHECK_FALSE(q.sm.model.has_pore_pressures());
  CHECK_FALSE(q.sm.model.has_external_loads());
}

TEST_CASE("an earthquake does not deepen the critical depth", "[scene_file][effects]") {
  // The small slope dry and under kh 0.2 (out of the face): the pseudo-static force only adds
  // to what drives the face blocks out, so Ds cannot grow (at the search's 2 m resolution).
  const auto doc =
      io::parse_scene_file(std::string(FDEM_SOURCE_DIR) + "/tests/scenes/small_slope.toml");
  fdem::scene quake = doc.scene;
  pseudo_static q;
  q.kh = 0.2;
  quake.options.set(scene_effect_names::seismic, q);
  const auto dry = critical_depth<plane_strain>(doc.scene);
  const auto wet = critical_depth<plane_strain>(quake);
  REQUIRE(dry.result.found);
  REQUIRE(wet.result.found);
  CHECK(wet.result.depth <= dry.result.depth);
}
